// Untextured pixel-space quads (the views' background gradient): the vertex colour alone.
#version 330 core
in vec2 v_uv;
in vec4 v_color;
out vec4 frag;
void main() { frag = v_color; }
