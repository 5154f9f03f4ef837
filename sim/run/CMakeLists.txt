# jointsynth::sim::run — run folders (each reader beside its writer), the report, comparisons, VTK export, stability.
jointsynth_add_room(
  SOURCES
    bench.cc
    body_surfaces.cc
    contact_depth.cc
    method_comparison.cc
    opensim_export.cc
    output_folder.cc
    report_html.cc
    run_files.cc
    run_page.cc
    run_report.cc
    scene_surfaces.cc
    simulation.cc
    stability.cc
    surface_export.cc
    transforms_csv.cc
    vtk_export.cc
  PUBLIC jointsynth::sim::search jointsynth::bridge::render
  PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
