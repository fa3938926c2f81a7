#version 450 core
// Desktop OpenGL 4.5 core. Precision qualifiers are accepted and ignored: the shader bodies are
// written once, for this profile and for WebGL2 (prelude_es300.glsl).
precision highp float;
precision highp int;
