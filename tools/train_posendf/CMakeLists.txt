# SPDX-License-Identifier: MIT
# train_posendf: trains bodyfit's Pose-NDF prior (offline, not in CI). See README.md here.
add_library(posendf_train STATIC posendf_train.cc exact_distance_prior.cc)
target_include_directories(posendf_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(posendf_train PUBLIC bodyfit_prior bodyfit_motion)

add_executable(train_posendf main.cc)
target_link_libraries(train_posendf PRIVATE posendf_train CLI11::CLI11 nlohmann_json::nlohmann_json)
