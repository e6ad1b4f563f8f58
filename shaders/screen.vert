// Pixel-space quads (labels, label backdrops, background gradients): origin top-left, y down.
#version 330 core
layout(location = 0) in vec2 a_pixel;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
uniform vec2 u_fb_size;
uniform float u_z; // clip-space depth (0; just short of the far plane for backgrounds)
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = vec4(a_pixel.x / u_fb_size.x * 2.0 - 1.0, 1.0 - a_pixel.y / u_fb_size.y * 2.0, u_z, 1.0);
}
