// The skinning pass draws nothing (GL_RASTERIZER_DISCARD); a program still wants a fragment stage.
#version 330 core
out vec4 frag;
void main() { frag = vec4(0.0); }
