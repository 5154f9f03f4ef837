# jointsynth::sim::search — the V0 and load solves, the contact evaluator, Fletcher-Reeves, the step loop and tracking, the axis fit.
jointsynth_add_room(
  SOURCES
    axis_fit.cc
    contact_evaluator.cc
    contact_model.cc
    fletcher_reeves.cc
    load_solve.cc
    method.cc
    path_search.cc
    placement.cc
    pose_measure_fields.cc
    press_v0.cc
    volume_constraint.cc
  PUBLIC jointsynth::sim::scene jointsynth::voxel::contact jointsynth::bridge::collision)
