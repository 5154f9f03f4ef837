// jointsynth slice VOLUME [--labels L] --plane sagittal|coronal|axial --index k --out f.png
//   [--colormap grey|hot|ramp:...|spline:...] [--window lo,hi] [--shading constant|smooth]
//   [--structures ops.toml] [--highlight STRUCT] [--zoom u0,v0,u1,v1 ...] [--width N] [--force]
// Renders one slice with the thesis's display techniques (docs/method.md#modelling, voxel/segmentation/slice_display.h).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tools/cli_util.h"
#include "tools/command.h"
#include "voxel/segmentation/seg_script.h"
#include "voxel/segmentation/slice_display.h"
#include "voxel/imaging/volume_io.h"

namespace jointsynth::tools {
namespace {

bool ParseDoubles(const std::string& text, size_t n, std::vector<double>* out) {
  out->clear();
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    try {
      size_t used = 0;
      const std::string item = text.substr(pos, comma - pos);
      out->push_back(std::stod(item, &used));
      if (used != item.size()) return false;
    } catch (const std::exception&) {
      return false;
    }
    pos = comma + 1;
  }
  return out->size() == n;
}

}  // namespace

int SliceMain(int argc, char** argv) {
  CLI::App app{"Render one slice of a volume to PNG: colour maps by ramp waves or spline control points,\n"
               "constant or smooth shading, label blending R = B(1 - a) + F a, a highlighted structure, and a\n"
               "nested magnification stack. Display coordinates u (columns), v (rows) are voxel units of the\n"
               "slice: sagittal u = j, v = k flipped; coronal u = i, v = k flipped; axial u = i, v = j.",
               "jointsynth slice"};
  std::string volume_path, labels_path, plane_name, out_path, colormap = "grey", window, shading = "constant";
  std::string structures_path, highlight;
  std::vector<std::string> zooms;
  int index = -1, width = 512;
  bool force = false;
  app.add_option("VOLUME", volume_path, "scan volume (NIfTI, NRRD, MetaImage, or a DICOM series folder)")->required();
  app.add_option("--labels", labels_path, "label map to blend over the data");
  app.add_option("--plane", plane_name, "sagittal (fixes i), coronal (fixes j) or axial (fixes k)")->required();
  app.add_option("--index", index, "slice index along the fixed axis")->required()
      ->check(Checked(CountRule(65535, false, "a voxel index")));
  app.add_option("--out", out_path, "PNG to write")->required();
  app.add_option("--colormap", colormap, "grey, hot, ramp:sr,rr,sg,rg,sb,rb or spline:t,r,g,b;... (default grey)");
  app.add_option("--window", window, "lo,hi intensities mapped to t = 0 and 1 (default: the volume's min,max)");
  app.add_option("--shading", shading, "constant (flat voxels) or smooth (bilinear) (default constant)");
  app.add_option("--structures", structures_path,
                 "ops script whose [[structure]] tables give names, colours and alpha (default: the built-in five)");
  app.add_option("--highlight", highlight, "structure to highlight (label value or name)");
  app.add_option("--zoom", zooms, "u0,v0,u1,v1 magnification region; repeat for a nested stack (each inside the last)");
  app.add_option("--width", width, "output width in pixels; the height keeps the physical aspect (default 512)")
      ->check(Checked(NumberRule{1, 8192, true, false, false, "pixels"}));
  app.add_flag("--force", force, "overwrite --out if it exists");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ExitForParse(app, e);
  }
  const auto usage_error = [](const std::string& message) {
    Note("%s\n", message.c_str());
    return kExitUsage;
  };
  SliceRenderOptions o;
  if (!ParseSlicePlane(plane_name, &o.plane) || o.plane == SlicePlane::kVolume)
    return usage_error("--plane: expected sagittal, coronal or axial, got '" + plane_name + "'");
  o.index = index;
  o.width_px = width;
  Expected<ColorMap> map = ParseColorMap(colormap);
  if (!map) return usage_error("--colormap: " + map.error().message);
  o.colormap = *map;
  if (shading == "smooth") o.shading = Shading::kSmooth;
  else if (shading != "constant") return usage_error("--shading: expected constant or smooth, got '" + shading + "'");
  std::vector<double> v;
  if (!window.empty()) {
    if (!ParseDoubles(window, 2, &v)) return usage_error("--window: expected lo,hi");
    o.auto_window = false;
    o.window_lo = v[0], o.window_hi = v[1];
  }
  for (const std::string& z : zooms) {
    if (!ParseDoubles(z, 4, &v)) return usage_error("--zoom: expected u0,v0,u1,v1, got '" + z + "'");
    o.zoom_stack.push_back({v[0], v[1], v[2], v[3]});
  }
  o.structures = DefaultStructures();
  if (!structures_path.empty()) {
    Expected<SegScript> script = ReadSegScript(structures_path);
    if (!script) return ReportError(script.error());
    o.structures = script->structures;
  }
  if (!highlight.empty()) {
    for (const Structure& s : o.structures)
      if (s.name == highlight || std::to_string(s.label) == highlight) o.highlight_label = s.label;
    if (o.highlight_label == 0) return usage_error("--highlight: no structure '" + highlight + "'");
  }
  if (std::optional<Error> there = RefuseExistingOutput(out_path, force)) return ReportError(*there);

  Expected<ScalarImage> image = ReadFiniteScalarImage(volume_path);
  if (!image) return ReportError(image.error());
  Expected<LabelImage> labels = LabelImage{};
  if (!labels_path.empty()) {
    labels = ReadLabelImage(labels_path);
    if (!labels) return ReportError(labels.error());
  }
  Expected<RgbImage> rgb = RenderSlice(*image, labels_path.empty() ? nullptr : &*labels, o);
  if (!rgb) return ReportError(rgb.error());
  if (Expected<bool> ok = WritePng(out_path, *rgb); !ok) return ReportError(ok.error());
  Note("%s %d → %s (%d × %d)\n", plane_name.c_str(), index, out_path.c_str(), rgb->width,
               rgb->height);
  return kExitOk;
}

}  // namespace jointsynth::tools
