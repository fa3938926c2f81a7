# Writes a C++ source that holds the text of INPUT as `const char NAME[]` in namespace NAMESPACE:
# shaders stay .glsl files in the repository and are embedded at build time.
# cmake -DINPUT=a.glsl -DOUTPUT=a.cpp -DNAME=kA -DNAMESPACE=ns -P embed_text.cmake
file(READ "${INPUT}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
file(WRITE "${OUTPUT}.tmp"
     "// Generated from ${INPUT} by cmake/embed_text.cmake: edit the .glsl file.\n"
     "namespace ${NAMESPACE} {\nextern const char ${NAME}[] = {${bytes} '\\0'};\n}\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
