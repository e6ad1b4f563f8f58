// Vertices already skinned by skin.vert (world position, normal, linear overlay colour), for the
// lit pass and the shadow pass. u_shadow = 1 flattens the posed mesh onto the ground along the
// key light (planar shadow).
#version 330 core
layout(location = 0) in vec3 a_world;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_overlay;

uniform mat4 u_view_proj;
uniform int u_shadow;
uniform vec3 u_key_dir;
uniform float u_ground_y;

out vec3 v_world;
out vec3 v_normal;
out vec4 v_overlay;

void main() {
  vec3 world = a_world;
  if (u_shadow == 1) {
    vec3 l = normalize(u_key_dir);
    float h = max(world.y - u_ground_y, 0.0);
    world = world - l * (h / max(l.y, 0.2));
    world.y = u_ground_y + 0.002;
  }
  v_world = world;
  v_normal = a_normal;
  v_overlay = a_overlay;
  gl_Position = u_view_proj * vec4(world, 1.0);
}
