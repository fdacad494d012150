#pragma once
// Procedural shapes in their local frame, and baking a local-to-world transform into a mesh.
// Every mesh built here has one unit normal and one uv per vertex, and triangles that are counter-clockwise
// seen from the side the normal points to.
#include <glm/glm.hpp>

#include "scene/Scene.h"

namespace ml {

// A quad of size w x h in the local xy plane, centred at the origin, normal +z; uv (0,0) at (-w/2, -h/2).
Mesh makeQuad(glm::vec2 size);
// An axis-aligned box centred at the origin: 6 faces, 4 vertices each (24), flat outward normals.
Mesh makeBox(glm::vec3 size);
// An icosphere of the given radius centred at the origin: an icosahedron subdivided `subdivisions` times
// (20 * 4^subdivisions triangles). Smooth normals p/r; with `inward`, normals -p/r and the winding reversed
// so that triangles are counter-clockwise seen from inside.
Mesh makeIcosphere(float radius, int subdivisions, bool inward);

// M = T * R * S: scale, then rotate (about a unit axis, right-handed, degrees), then translate.
glm::mat4 composeTransform(const glm::vec3& translate, const glm::vec3& rotateAxis, float rotateDeg,
                           const glm::vec3& scale);

// Transforms positions by m and normals by its inverse transpose (renormalised). A mirroring m (negative
// determinant) also flips the winding so that triangles stay counter-clockwise around their normals. A normal
// that comes out with zero length (singular m, or a zero source normal) is replaced by the triangle's face
// normal, or +z when that is degenerate too; no NaN is ever produced.
void transformMesh(Mesh& mesh, const glm::mat4& m);

// The unit normal of triangle (a, b, c) by the right-hand rule, or fallback for a zero-area triangle.
glm::vec3 faceNormal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c,
                     const glm::vec3& fallback = glm::vec3(0.0f, 0.0f, 1.0f));

}  // namespace ml
