// Anti-aliased minor/major grid lines, soft contact blobs under the characters, and a fade into
// the background with distance. Opaque: the view's background gradient is computed here (the
// renderer draws the background after the floor, only where nothing else was drawn), so
// llvmpipe neither blends these pixels nor shades the background under them. Divisions are
// multiplications by inverses from the renderer (this shader covers most of the view).
#version 330 core
in vec2 v_xz;
uniform float u_inv_spacing;
uniform vec2 u_center;
uniform float u_fade;
uniform vec4 u_blobs[4]; // xy centre, z 1 / radius, w strength (0 = unused)
uniform vec3 u_floor;
uniform vec3 u_minor;
uniform vec3 u_major;
uniform vec3 u_bg_top;    // the background gradient at the view's top and bottom rows
uniform vec3 u_bg_bottom;
uniform vec2 u_view_rows; // the view's lowest row (window coordinates), 1 / its height
out vec4 frag;

// Line coverage along each axis for lines every `cells` grid units (c in grid units, w their
// screen derivative, iw = 1 / w); each axis fades on its own as its lines get denser than a few
// pixels (one max() over both axes would show a seam along the screen diagonals).
float lines(vec2 c, vec2 w, vec2 iw, float cells) {
  vec2 cc = c * (1.0 / cells), ww = w * (1.0 / cells);
  vec2 line = 1.0 - min(abs(fract(cc - 0.5) - 0.5) * (iw * cells), 1.0);
  vec2 fade = 1.0 - smoothstep(vec2(0.25), vec2(0.6), ww);
  return max(line.x * fade.x, line.y * fade.y);
}

void main() {
  vec2 c = v_xz * u_inv_spacing;
  vec2 w = max(fwidth(c), vec2(1e-5)); // one derivative for both line sets
  vec2 iw = 1.0 / w;
  float minor = lines(c, w, iw, 1.0);
  float major = lines(c, w, iw, 4.0);
  vec3 col = mix(u_floor, u_minor, minor * 0.7);
  col = mix(col, u_major, major * 0.85);
  float shade = 1.0;
  // A fixed trip count (unrolled): a loop bound read from a uniform is very slow on llvmpipe.
  for (int i = 0; i < 4; ++i) {
    vec2 d = (v_xz - u_blobs[i].xy) * u_blobs[i].z;
    float q = max(1.0 - dot(d, d), 0.0);
    shade -= u_blobs[i].w * q * q; // smooth falloff to 0 at the radius
  }
  col *= clamp(shade, 0.3, 1.0);
  float r = length(v_xz - u_center);
  float up = (gl_FragCoord.y - u_view_rows.x) * u_view_rows.y;
  vec3 bg = mix(u_bg_bottom, u_bg_top, up);
  frag = vec4(mix(bg, col, 1.0 - smoothstep(u_fade * 0.55, u_fade, r)), 1.0);
}
