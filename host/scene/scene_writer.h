#pragma once
// Writes a Scene as the JSON that load_scene reads (docs/scene-format.md), every setting
// spelled out, numbers in round-trip precision; atomically (temporary file, then rename).
#include <string>

#include "scene/scene.h"

namespace bc {

std::string scene_to_json(const Scene& scene);
void write_scene(const Scene& scene, const std::string& path);

}  // namespace bc
