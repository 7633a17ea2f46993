add_library(bodyfit_fit STATIC
  bench_metrics.cc
  body_evaluator.cc
  camera_init.cc
  depth_hypotheses.cc
  fit_options.cc
  fitter.cc
  joint_visibility.cc
  lifter.cc
  joint_completion.cc
  model_points.cc
  pose_prior.cc
  sequence.cc
  synthetic.cc)
target_link_libraries(bodyfit_fit PUBLIC bodyfit_model bodyfit_keypoints Ceres::ceres)
