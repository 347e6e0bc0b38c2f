#include "fit/mesh_preview.h"

#include "fit/parallel_for.h"

namespace bc::fit {

RenderedImage render_mesh(const MeshBvh& bvh, const FrameSetup& frame, glm::dvec3 camera_position, int threads,
                          std::vector<glm::dvec3>* hits)
{
  const RenderParams& p = frame.params;
  RenderedImage img;
  img.width = p.width;
  img.height = p.height;
  img.pixels.resize(static_cast<size_t>(p.width) * p.height);
  if (hits) hits->assign(img.pixels.size(), camera_position);
  parallel_for(static_cast<size_t>(p.height), threads, [&](size_t j) {
    for (int i = 0; i < p.width; ++i) {
      glm::dvec3 dir = cpu64::camera_ray(&p, i, static_cast<int>(j));
      cpu64::RayResult res{};
      res.status = BC_STATUS_MISS;
      MeshBvh::RayHit hit;
      if (bvh.intersect(camera_position, dir, hit)) {
        res.status = BC_STATUS_NEWTON;
        res.t = hit.t;
        res.normal = bvh.face_normal(hit.triangle);
        if (hits) (*hits)[j * p.width + i] = camera_position + hit.t * dir;
      }
      cpu64::real4 c = cpu64::shade(&p, res, dir);
      PixelResult& out = img.pixels[j * p.width + i];
      out = {};
      out.rgba = {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z), static_cast<float>(c.w)};
      out.normal_depth = {static_cast<float>(res.normal.x), static_cast<float>(res.normal.y),
                          static_cast<float>(res.normal.z), static_cast<float>(res.t)};
      out.status = static_cast<uint>(res.status);
    }
  });
  img.stats = summarize(img.pixels);
  return img;
}

}  // namespace bc::fit
