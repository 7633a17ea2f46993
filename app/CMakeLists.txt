# SPDX-License-Identifier: MIT
# bodyfit_app: the commands of the bodyfit CLI as a library (one fit item, batch pairing and
# sharding, the subcommands' options and runners), so that tests/app and fuzz/fuzz_fit_item can
# call them as functions. The executable is only main.cc (start-up, asset paths, errors).
add_library(bodyfit_app STATIC
  batch.cc
  denoise_command.cc
  fit_command.cc
  fit_item.cc
  model_commands.cc
  prior_commands.cc
  sequence.cc
  view.cc)
target_include_directories(bodyfit_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bodyfit_app
  PUBLIC bodyfit_model bodyfit_io bodyfit_render bodyfit_prior CLI11::CLI11
  PRIVATE Threads::Threads nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)

add_executable(bodyfit main.cc)
target_link_libraries(bodyfit PRIVATE bodyfit_app CLI11::CLI11)
# The assets folder relative to the installed binary (README "Installing"), and the source tree's
# assets/ as the last fallback (core/asset_paths.h ResolveAssetPaths).
file(RELATIVE_PATH BODYFIT_INSTALL_ASSETS_REL "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_DATADIR}/bodyfit")
target_compile_definitions(bodyfit PRIVATE
  BODYFIT_VERSION="${PROJECT_VERSION}"
  BODYFIT_INSTALL_ASSETS_REL="${BODYFIT_INSTALL_ASSETS_REL}"
  BODYFIT_SOURCE_ASSETS_DIR="${BODYFIT_ASSETS_DIR}")
install(TARGETS bodyfit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
