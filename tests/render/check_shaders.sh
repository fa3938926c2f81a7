#!/usr/bin/env bash
# Compiles every shader of the GPU backend as GLSL 4.50 core and as GLSL ES 3.00 (WebGL2) with
# glslangValidator, each with and without the backend's defines, as the backend joins them:
# the profile's prelude, then the shader body. Fails on the first shader a profile rejects.
# Usage: check_shaders.sh SHADER_DIR WORK_DIR
set -euo pipefail
shaders=$1 work=$2
mkdir -p "$work"
command -v glslangValidator >/dev/null || { echo "glslangValidator missing (glslang-tools)" >&2; exit 1; }
checked=0
for profile in gl450 es300; do
  for body in "$shaders"/*.vert.glsl "$shaders"/*.frag.glsl; do
    stage=${body%.glsl}; stage=${stage##*.}
    name=$(basename "$body" ."$stage".glsl)
    for defines in "" "ANATOMY_INTEGER"; do
      out="$work/$name.$profile${defines:+.$defines}.$stage"
      cat "$shaders/prelude_$profile.glsl" > "$out"
      [[ -n $defines ]] && echo "#define $defines" >> "$out"
      cat "$body" >> "$out"
      if ! glslangValidator "$out" > "$out.log" 2>&1; then
        echo "$body does not compile as $profile${defines:+ with $defines}:" >&2
        cat "$out.log" >&2
        exit 1
      fi
      checked=$((checked + 1))
    done
  done
done
echo "check_shaders: $checked compilations passed (GLSL 4.50 core and GLSL ES 3.00)"
