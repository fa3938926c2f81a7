#version 300 es
// WebGL2 (GLSL ES 3.00): every float, int and sampler in full precision, as on the desktop.
precision highp float;
precision highp int;
precision highp sampler2D;
precision highp sampler3D;
precision highp isampler3D;
