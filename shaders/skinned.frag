// Shading of the skinned characters (vertices from posed.vert): a warm key light, a cool fill,
// a rim light from behind, a sky/ground hemisphere ambient darkened near the floor (cheap contact occlusion), and a little
// specular. Overlay colours replace the body colour by their alpha; triangles flagged in
// u_tri_flags (indexed by gl_PrimitiveID) are painted penetration red.
#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_overlay; // linear colour, alpha = overlay strength

uniform vec3 u_body;  // linear (the renderer converts from sRGB)
uniform vec3 u_eye;
uniform vec3 u_key_dir;
uniform vec3 u_fill_dir;
uniform vec3 u_rim_dir;
uniform samplerBuffer u_tri_flags;
uniform int u_flags_base; // first texel of this instance's triangle flags, -1 = none
uniform vec3 u_penetration; // linear
uniform float u_ground_y;
uniform float u_ao_height;

out vec4 frag;

void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(u_eye - v_world);
  vec3 albedo = mix(u_body, v_overlay.rgb, v_overlay.a);
  bool pen = u_flags_base >= 0 && texelFetch(u_tri_flags, u_flags_base + gl_PrimitiveID).r > 0.0;
  if (pen) albedo = u_penetration;

  vec3 kd = normalize(u_key_dir), fd = normalize(u_fill_dir), rd = normalize(u_rim_dir);
  float key = clamp((dot(n, kd) + 0.15) / 1.15, 0.0, 1.0);
  float fill = clamp((dot(n, fd) + 0.3) / 1.3, 0.0, 1.0);
  float facing = max(dot(n, v), 0.0);
  float rim = pow(1.0 - facing, 3.0) * clamp(dot(n, rd) * 0.6 + 0.4, 0.0, 1.0);
  vec3 ambient = mix(vec3(0.16, 0.15, 0.14), vec3(0.30, 0.32, 0.36), 0.5 + 0.5 * n.y);
  float ao = mix(0.55, 1.0, smoothstep(0.0, u_ao_height, v_world.y - u_ground_y));
  vec3 h = normalize(kd + v);
  float spec = pow(max(dot(n, h), 0.0), 40.0) * 0.12 * step(0.0, dot(n, kd));

  vec3 c = albedo * (ambient * ao + vec3(1.0, 0.95, 0.88) * (0.95 * key) +
                     vec3(0.55, 0.63, 0.78) * (0.32 * fill));
  c += vec3(spec) + rim * 0.28 * vec3(0.85, 0.92, 1.0);
  if (pen) c = max(c, albedo * 0.6); // penetrations stay clearly red in shadow
  frag = vec4(sqrt(clamp(c, 0.0, 1.0)), 1.0); // gamma 2 (cheaper than pow on llvmpipe)
}
