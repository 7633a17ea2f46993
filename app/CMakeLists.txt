# SPDX-License-Identifier: MIT
# One item of `bodyfit fit` as a library, so that fuzz/fuzz_fit_item can drive it too.
add_library(bodyfit_fit_item STATIC fit_item.cc)
target_include_directories(bodyfit_fit_item PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bodyfit_fit_item PUBLIC bodyfit_model bodyfit_io bodyfit_render bodyfit_prior CLI11::CLI11
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(bodyfit
  batch.cc
  fit_command.cc
  main.cc
  model_commands.cc)
target_include_directories(bodyfit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bodyfit PRIVATE bodyfit_fit_item bodyfit_model bodyfit_io bodyfit_render CLI11::CLI11 Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(bodyfit PRIVATE
  BODYFIT_VERSION="${PROJECT_VERSION}"
  BODYFIT_DEFAULT_MODEL="${BODYFIT_ASSETS_DIR}/body_model/bodyfit_neutral.bfm")
# Pose-NDF prior commands (project, sample, prior-eval, prior-info).
target_sources(bodyfit PRIVATE prior_commands.cc)
target_link_libraries(bodyfit PRIVATE bodyfit_prior)
