# SPDX-License-Identifier: MIT
# train_lifter: the keypoint lifter's data (make_lifter_data) and its trainer (train_lifter.py,
# Debian's python3-torch); offline, not in CI. See README.md here.
add_executable(make_lifter_data make_lifter_data.cc ${PROJECT_SOURCE_DIR}/tools/bench/hard_cases.cc)
target_include_directories(make_lifter_data PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(make_lifter_data PRIVATE bodyfit_fit bodyfit_prior bodyfit_motion CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(make_lifter_data PRIVATE BODYFIT_ASSETS_DIR="${BODYFIT_ASSETS_DIR}")
