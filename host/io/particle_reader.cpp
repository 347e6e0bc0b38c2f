#include "io/particle_reader.h"

#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "io/particles/particle_formats.h"
#include "io/mapped_file.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

// Files above this are refused before they are read (50M particles in ASCII fit well below).
constexpr uint64_t kMaxFileBytes = 8ull << 30;

enum class Kind { Vtk, VtkXml, Bgeo, Ply, Xyz, Csv, Npy };

Kind format_of(const std::string& path)
{
  std::string name = particles::lower(fs::path(path).filename().string());
  auto ends = [&](const char* e) {
    size_t n = std::strlen(e);
    return name.size() >= n && name.compare(name.size() - n, n, e) == 0;
  };
  if (ends(".vtk")) return Kind::Vtk;
  if (ends(".bgeo") || ends(".bgeo.gz")) return Kind::Bgeo;
  if (ends(".ply")) return Kind::Ply;
  if (ends(".xyz")) return Kind::Xyz;
  if (ends(".csv")) return Kind::Csv;
  if (ends(".vtu") || ends(".vtp")) return Kind::VtkXml;
  if (ends(".npy")) return Kind::Npy;
  std::string ext = fs::path(path).extension().string();
  fail(path, ": unknown particle format ", ext.empty() ? std::string("(no extension)") : particles::printable(ext),
       " (expected .vtk, .vtu, .vtp, .bgeo, .ply, .xyz, .csv or .npy)");
}

}  // namespace

ParticleSet parse_particles(std::string_view data, const std::string& path)
{
  Kind kind = format_of(path);
  if (data.empty()) fail(path, ": empty file");
  ParticleSet out;
  out.source = path;
  switch (kind) {
    case Kind::Vtk: particles::read_vtk(data, path, out); break;
    case Kind::Bgeo: particles::read_bgeo(data, path, out); break;
    case Kind::Ply: particles::read_ply(data, path, out); break;
    case Kind::Xyz: particles::read_xyz(data, path, out); break;
    case Kind::Csv: particles::read_csv(data, path, out); break;
    case Kind::VtkXml: particles::read_vtk_xml(data, path, out); break;
    case Kind::Npy: particles::read_npy(data, path, out); break;
  }
  return out;
}

ParticleSet read_particles(const std::string& path)
{
  format_of(path);  // an unknown format fails before the file is touched
  MappedFile file(path, "particle file", kMaxFileBytes);
  return parse_particles(file.bytes(), path);
}

}  // namespace bc
