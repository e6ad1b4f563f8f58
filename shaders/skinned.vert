// The characters' vertex shader, for the lit pass and the shadow pass: linear blend skinning of
// the bind-pose vertex (up to 8 influences: two uvec4/vec4 pairs; joint matrices from a buffer
// texture, 3 RGBA32F texels per joint: the rows of world * inverse_bind, so characters with
// hundreds of joints need no uniform space) and its overlay colour. The buffer textures hold the
// whole frame (uploaded once); each instance only sets its base offsets. u_shadow = 1 flattens
// the posed mesh onto the ground along the key light (planar shadow).
// Skinning here rather than once per frame into a buffer by transform feedback: on llvmpipe the
// transform feedback pass cost ~1.5 ms per frame for two 20k-vertex characters with an empty
// shader, more than skinning again in each pass.
#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in uvec4 a_joints0;
layout(location = 3) in uvec4 a_joints1;
layout(location = 4) in vec4 a_weights0;
layout(location = 5) in vec4 a_weights1;

uniform samplerBuffer u_palette; // every instance of the frame, one after the other
uniform int u_palette_base;      // first texel of this instance's joints
uniform int u_influences;        // 4 or 8
uniform samplerBuffer u_overlay; // RGBA8 per vertex, every painted instance of the frame
uniform int u_overlay_base;      // first texel of this instance's colours, -1 = none

uniform mat4 u_view_proj;
uniform int u_shadow;
uniform vec3 u_key_dir;
uniform float u_ground_y;

out vec3 v_world;
out vec3 v_normal;
out vec4 v_overlay; // linear colour, alpha = overlay strength

void add_joint(uint j, float w, inout vec4 r0, inout vec4 r1, inout vec4 r2) {
  int b = u_palette_base + int(j) * 3;
  r0 += w * texelFetch(u_palette, b);
  r1 += w * texelFetch(u_palette, b + 1);
  r2 += w * texelFetch(u_palette, b + 2);
}

void main() {
  vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);
  add_joint(a_joints0.x, a_weights0.x, r0, r1, r2);
  add_joint(a_joints0.y, a_weights0.y, r0, r1, r2);
  add_joint(a_joints0.z, a_weights0.z, r0, r1, r2);
  add_joint(a_joints0.w, a_weights0.w, r0, r1, r2);
  if (u_influences > 4) {
    add_joint(a_joints1.x, a_weights1.x, r0, r1, r2);
    add_joint(a_joints1.y, a_weights1.y, r0, r1, r2);
    add_joint(a_joints1.z, a_weights1.z, r0, r1, r2);
    add_joint(a_joints1.w, a_weights1.w, r0, r1, r2);
  }
  vec4 p = vec4(a_position, 1.0);
  vec3 world = vec3(dot(r0, p), dot(r1, p), dot(r2, p));
  vec4 n = vec4(a_normal, 0.0);
  v_normal = vec3(dot(r0, n), dot(r1, n), dot(r2, n));
  v_overlay = u_overlay_base >= 0 ? texelFetch(u_overlay, u_overlay_base + gl_VertexID) : vec4(0.0);
  v_overlay.rgb *= v_overlay.rgb; // sRGB to linear (gamma 2, as the fragment shader's output)
  if (u_shadow == 1) {
    vec3 l = normalize(u_key_dir);
    float h = max(world.y - u_ground_y, 0.0);
    world = world - l * (h / max(l.y, 0.2));
    world.y = u_ground_y + 0.002;
  }
  v_world = world;
  gl_Position = u_view_proj * vec4(world, 1.0);
}
