// A coarse stand-in of a character's mesh for the planar shadow pass. The shadow is one flat
// translucent silhouette on the floor, so it does not need every triangle: vertex clustering on
// the bind pose (cells of about 1/90 of the character's size, never merging vertices whose
// dominant joint differs, so separate limbs stay separate when they move) keeps one
// representative vertex per cell and the triangles whose three corners fall in three different
// cells. The proxy indexes the mesh's own vertices, so the skinned vertex buffer of the frame is
// shared with the lit pass: it costs nothing per frame but fewer triangles to draw.
// Pure CPU code (tests check it without GL).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace tactile {
struct Mesh;
struct Skin;
} // namespace tactile

namespace tactile::render {

/// Shadow triangles of `mesh` (indices into its vertices, winding kept, each cell triple once).
/// `cells` is the number of clustering cells along the bind pose's largest extent. Returns the
/// mesh's own triangles when clustering would not remove at least a third of them (already
/// coarse meshes). `skin` may be empty (one joint for every vertex). Indices out of range are
/// the caller's problem (the renderer validates the mesh first).
std::vector<std::array<uint32_t, 3>> shadow_proxy_triangles(const Mesh& mesh, const Skin& skin,
                                                            int cells = 90);

} // namespace tactile::render
