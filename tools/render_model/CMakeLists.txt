add_executable(render_model render_model.cc)
target_link_libraries(render_model PRIVATE bodyfit_render bodyfit_model CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(render_model PRIVATE BODYFIT_ASSETS_DIR="${BODYFIT_ASSETS_DIR}")
