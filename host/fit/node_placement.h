#pragma once
// Initial nodes inside the target: centres on an approximate medial axis (shrinking balls
// from surface samples), chosen greedily to cover the surface, and support radii from the
// distance to the surface.
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "fit/fit_samples.h"
#include "fit/mesh_bvh.h"
#include "scene/scene.h"

namespace bc::fit {

struct MedialBall {
  glm::dvec3 centre;
  double radius;         // distance to the surface
  uint32_t surface_sample;
};

// One inscribed ball per surface sample in `samples` (the first `count` of them), touching
// the surface at that sample; balls that leave the shape (winding number <= 0.5, e.g. through
// a hole) or are tiny are dropped.
std::vector<MedialBall> medial_balls(const MeshBvh& bvh, const FitSamples& samples, size_t count, int threads);

// `count` balls that together cover the surface samples: greedy maximum coverage with a
// tolerance halved each time everything is covered. Fails (naming `source`) when fewer
// candidates exist than nodes requested.
std::vector<MedialBall> choose_covering_balls(const std::vector<MedialBall>& candidates, const FitSamples& samples,
                                              size_t count, const std::string& source);

// The support radius R at which a node of strength s alone reaches F = T at distance
// `surface_distance` from its centre (R = distance / sqrt(q_T), s k(q_T) = T).
double support_radius_for(const FieldSettings& field, double strength, double surface_distance);

// Nodes at the given centres, strength 1, radii from the distance to the surface
// (`radius_scale` scales that distance first).
std::vector<SceneNode> nodes_at_centres(const FieldSettings& field, const MeshBvh& bvh,
                                        const std::vector<glm::dvec3>& centres, double radius_scale,
                                        double min_distance);

// Scales every radius by one common factor so that F = T passes through the surface
// samples in the median (half of them inside the field's surface): the overlap of the nodes'
// supports makes the sum field reach further than each node alone. Returns the factor.
double balance_radii(const FieldSettings& field, std::vector<SceneNode>& nodes, const FitSamples& samples);

}  // namespace bc::fit
