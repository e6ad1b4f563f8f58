// Planar shadow: one flat translucent colour (the stencil keeps each pixel darkened once).
#version 330 core
uniform vec4 u_shadow_color;
out vec4 frag;
void main() { frag = u_shadow_color; }
