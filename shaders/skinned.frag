// Shading of the skinned characters (vertices from posed.vert): a warm key light, a cool fill,
// a rim light from behind, a sky/ground hemisphere ambient darkened near the floor (cheap contact occlusion), and a little
// specular. Overlay colours replace the body colour by their alpha; the renderer draws the
// penetrating triangles a second time with u_penetrating = 1 (penetration red).
// Per fragment cost matters on llvmpipe: the light directions come normalised, and the powers
// are products (pow is exp2(log2) there).
#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_overlay; // linear colour, alpha = overlay strength

uniform vec3 u_body;  // linear (the renderer converts from sRGB)
uniform vec3 u_eye;
uniform vec3 u_key_dir; // unit vectors
uniform vec3 u_fill_dir;
uniform vec3 u_rim_dir;
uniform int u_penetrating;  // 1: the penetration pass (albedo u_penetration)
uniform vec3 u_penetration; // linear
uniform float u_ground_y;
uniform float u_ao_height;

out vec4 frag;

void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(u_eye - v_world);
  vec3 albedo = mix(u_body, v_overlay.rgb, v_overlay.a);
  bool pen = u_penetrating == 1;
  if (pen) albedo = u_penetration;

  vec3 kd = u_key_dir, fd = u_fill_dir, rd = u_rim_dir;
  float key = clamp((dot(n, kd) + 0.15) / 1.15, 0.0, 1.0);
  float fill = clamp((dot(n, fd) + 0.3) / 1.3, 0.0, 1.0);
  float facing = max(dot(n, v), 0.0);
  float back = 1.0 - facing;
  float rim = back * back * back * clamp(dot(n, rd) * 0.6 + 0.4, 0.0, 1.0);
  vec3 ambient = mix(vec3(0.16, 0.15, 0.14), vec3(0.30, 0.32, 0.36), 0.5 + 0.5 * n.y);
  float ao = mix(0.55, 1.0, smoothstep(0.0, u_ao_height, v_world.y - u_ground_y));
  vec3 h = normalize(kd + v);
  float s8 = max(dot(n, h), 0.0);
  s8 *= s8;
  s8 *= s8;
  s8 *= s8;                     // ^8
  float s32 = s8 * s8;          // ^16
  s32 *= s32;                   // ^32
  float spec = s32 * s8 * 0.12 * step(0.0, dot(n, kd)); // ^40

  vec3 c = albedo * (ambient * ao + vec3(1.0, 0.95, 0.88) * (0.95 * key) +
                     vec3(0.55, 0.63, 0.78) * (0.32 * fill));
  c += vec3(spec) + rim * 0.28 * vec3(0.85, 0.92, 1.0);
  if (pen) c = max(c, albedo * 0.6); // penetrations stay clearly red in shadow
  frag = vec4(sqrt(clamp(c, 0.0, 1.0)), 1.0); // gamma 2 (cheaper than pow on llvmpipe)
}
