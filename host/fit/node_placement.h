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

// The balls, thinned so that no kept ball's centre lies within `spacing` x its radius of
// another kept centre (smallest balls first, so thin parts keep theirs): neighbouring
// surface samples give nearly the same inscribed ball, and as inside samples these
// duplicates only cost solver time.
std::vector<MedialBall> spaced_balls(const std::vector<MedialBall>& balls, double spacing);

// Two overlapping balls of the medial axis whose centres nothing else lies between: the
// centres are d apart, d < r_a + r_b and d > min(r_a, r_b), and no other ball's centre lies
// within d / 2 of the midpoint, so the segment between the centres lies inside their union
// (inside the target).
struct AxisLink {
  uint32_t a, b;  // indices into the balls
};
std::vector<AxisLink> axis_links(const std::vector<MedialBall>& balls, double diagonal);

// The shortest links that join the balls into one tree per part of the target (a minimum
// spanning forest, which along a leg is the chain of its balls): between overlapping balls
// (the segment lies inside their union), or up to twice as far apart where the segment
// stays well inside the target.
std::vector<AxisLink> axis_tree(const MeshBvh& bvh, const std::vector<MedialBall>& balls, double diagonal);

// The links' midpoints, with their exact distance to the surface. Along a leg the ball
// centres can lie a few radii apart, and without these the axis samples left the fitted field
// free to dip below T between them, breaking the leg.
std::vector<MedialBall> bridge_balls(const MeshBvh& bvh, const std::vector<MedialBall>& balls,
                                     const std::vector<AxisLink>& links);

// Which balls lie on a tube (a leg, a tail, a bar: their neighbours within twice their
// radius line up along one direction) rather than on a sheet or in a blob.
std::vector<char> balls_on_tubes(const std::vector<MedialBall>& candidates, double diagonal);

struct BallChoice {
  std::vector<MedialBall> balls;
  // Balls a complete cover at the relative tolerance alone needs: fewer nodes than this
  // leave some thin part as separate beads.
  size_t nodes_for_thin_parts = 0;
  glm::dvec3 thinnest_at{0};  // the centre of the smallest candidate ball on a tube
  double thinnest_radius = 0; // its radius (0: no tubes)
};

// `count` balls that together cover the surface samples: greedy set cover of the samples by
// the balls dilated by the tolerance, on tubes by at most relative_tolerance x the ball's radius, at the finest
// tolerance whose cover takes `count` balls, then refined at halved tolerances. The relative
// cap spaces the balls along a thin part (a leg of radius r) about 2 r apart, so that their
// fields join. Fails (naming `source`) when fewer candidates exist than nodes requested.
BallChoice choose_covering_balls(const std::vector<MedialBall>& candidates, const FitSamples& samples, size_t count,
                                 const std::string& source, double relative_tolerance = 0.5);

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

struct RadiusCalibration {
  int sweeps = 0;
  double last_step = 0;      // the largest |change of log R| in the last sweep
  size_t unreached = 0;      // surface samples outside every support after the last sweep
};

// Per-node radii after balance_radii: one common factor fits the body, where many supports
// overlap, and leaves thin parts (legs, tails) far inside the target, or outside every
// support. Each sweep, every surface sample asks for the change of log R that puts it on
// F = T if all the nodes reaching it took it (a first-order step, clamped); each node takes
// the mean of its samples' requests weighted by its share of dF/du there. A sample outside
// every support asks the node whose support boundary is nearest to grow until
// the sample lies inside its support. Radii stay within [min_radius, max_radius].
RadiusCalibration calibrate_radii(const FieldSettings& field, std::vector<SceneNode>& nodes, const FitSamples& samples,
                                  double min_radius, double max_radius, int max_sweeps = 40);

struct JoinRepair {
  size_t points = 0;        // points checked along the links
  size_t broken_links = 0;  // links with F < T somewhere along them and good balls on both sides
  size_t low_before = 0;    // points of the broken links (and around them) below the goal before the repair
  size_t low_after = 0;     // ... and after it (0 unless the sweeps ran out)
  size_t nodes_grown = 0;
  int sweeps = 0;
};

// After the fit: the segments of the medial axis lie inside the target, so F must reach T
// all along them, or a thin part (a leg, a handle) breaks into beads, which the least-squares
// fit accepts when few samples see the gap. On each link where F < T somewhere and that
// separates balls with F >= T at their centres, the node that raises F most at each point
// below margin x T (on the link and around it) grows: radii only ever grow, by small steps,
// and only at breaks, so the surface moves least; a point outside every support makes the
// nearest support reach it.
JoinRepair repair_axis_joins(const FieldSettings& field, std::vector<SceneNode>& nodes, const std::vector<MedialBall>& balls,
                             const std::vector<AxisLink>& links, double margin, double max_radius, int max_sweeps = 60);

}  // namespace bc::fit
