# SPDX-License-Identifier: MIT
# Offline tools: asset builders (run by hand, not in CI) and benchmarks.
add_subdirectory(build_body_model)
add_subdirectory(build_pose_set)
add_subdirectory(bench)
add_subdirectory(render_model)
add_subdirectory(train_posendf)
add_subdirectory(train_lifter)
