bodyfit_add_test(NAME app/cli_test SRCS cli_test.cc)
add_dependencies(app_cli_test bodyfit)
bodyfit_add_test(NAME app/fit_cli_test SRCS fit_cli_test.cc LINK_LIBS nlohmann_json::nlohmann_json)
add_dependencies(app_fit_cli_test bodyfit)
target_compile_definitions(app_fit_cli_test PRIVATE BODYFIT_README="${PROJECT_SOURCE_DIR}/README.md")
bodyfit_add_test(NAME app/batch_cli_test SRCS batch_cli_test.cc LINK_LIBS nlohmann_json::nlohmann_json bodyfit_render)
add_dependencies(app_batch_cli_test bodyfit)
# cmake --install into a temporary prefix; the installed binary must find the installed assets.
add_test(NAME app/install_test
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
          -DKEYPOINTS=${CMAKE_SOURCE_DIR}/assets/samples/000000000785_keypoints.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(app/install_test PROPERTIES TIMEOUT 300)
# The app's functions (bodyfit_app), without the binary.
bodyfit_add_test(NAME app/fit_item_test SRCS fit_item_test.cc LINK_LIBS bodyfit_app nlohmann_json::nlohmann_json)
bodyfit_add_test(NAME app/batch_test SRCS batch_test.cc LINK_LIBS bodyfit_app)
bodyfit_add_test(NAME app/sequence_test SRCS sequence_test.cc LINK_LIBS bodyfit_app nlohmann_json::nlohmann_json
  TinyGLTF::TinyGLTF)
# A one-node Slurm running the README's array script over two shards (README "Batch"); skipped
# (exit 77) where slurm-wlm / munge are missing or their daemons cannot start.
add_test(NAME app/slurm_array_test
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/slurm_array_test.sh $<TARGET_FILE:bodyfit> ${PROJECT_SOURCE_DIR}/README.md
          ${CMAKE_CURRENT_BINARY_DIR}/slurm_test ${BODYFIT_ASSETS_DIR}/samples/000000000785.jpg
          ${BODYFIT_ASSETS_DIR}/samples/000000000785_keypoints.json)
set_tests_properties(app/slurm_array_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)
bodyfit_add_test(NAME app/denoise_cli_test SRCS denoise_cli_test.cc LINK_LIBS nlohmann_json::nlohmann_json)
add_dependencies(app_denoise_cli_test bodyfit)
# `bodyfit view`: the page in headless Chromium (skipped without Debian's chromium) and bad input.
bodyfit_add_test(NAME app/view_cli_test SRCS view_cli_test.cc
  LINK_LIBS nlohmann_json::nlohmann_json bodyfit_io bodyfit_model bodyfit_render)
add_dependencies(app_view_cli_test bodyfit)
if(BODYFIT_HAVE_THREEJS)
  target_compile_definitions(app_view_cli_test PRIVATE BODYFIT_HAVE_THREEJS)
endif()
