# SPDX-License-Identifier: MIT
bodyfit_add_test(NAME io/gltf_animation_test SRCS gltf_animation_test.cc
  LINK_LIBS bodyfit_io bodyfit_motion TinyGLTF::TinyGLTF)
bodyfit_add_test(NAME io/motion_io_test SRCS motion_io_test.cc LINK_LIBS bodyfit_io nlohmann_json::nlohmann_json)
bodyfit_add_test(NAME io/camera_io_test SRCS camera_io_test.cc LINK_LIBS bodyfit_io)
bodyfit_add_test(NAME io/gltf_writer_test SRCS gltf_writer_test.cc
  LINK_LIBS bodyfit_io bodyfit_fit TinyGLTF::TinyGLTF)
bodyfit_add_test(NAME io/fit_json_test SRCS fit_json_test.cc LINK_LIBS bodyfit_io)
bodyfit_add_test(NAME io/gltf_scene_test SRCS gltf_scene_test.cc
  LINK_LIBS bodyfit_io bodyfit_fit TinyGLTF::TinyGLTF)

# Khronos glTF-Validator (npm gltf-validator, run with the machine's Node.js). The fixture test
# io/install_gltf_validator installs it into the build tree at test time (once; needs the npm
# registry); io/gltf_validator_test skips with a message where Node.js or the package is missing.
set(BODYFIT_GLTF_VALIDATOR_VERSION "2.0.0-dev.3.10")
set(validator_dir "${CMAKE_BINARY_DIR}/gltf_validator")
find_program(BODYFIT_NODE_EXECUTABLE node)
find_program(BODYFIT_NPM_EXECUTABLE npm)
if(NOT BODYFIT_NODE_EXECUTABLE)
  set(BODYFIT_NODE_EXECUTABLE "")
endif()
bodyfit_add_test(NAME io/gltf_validator_test SRCS gltf_validator_test.cc
  LINK_LIBS bodyfit_io bodyfit_fit nlohmann_json::nlohmann_json)
target_compile_definitions(io_gltf_validator_test PRIVATE
  BODYFIT_NODE="${BODYFIT_NODE_EXECUTABLE}"
  BODYFIT_GLTF_VALIDATOR_DIR="${validator_dir}"
  BODYFIT_GLTF_VALIDATE_JS="${CMAKE_CURRENT_SOURCE_DIR}/validate_gltf.js")
if(BODYFIT_NODE_EXECUTABLE AND BODYFIT_NPM_EXECUTABLE)
  add_test(NAME io/install_gltf_validator
    COMMAND ${CMAKE_COMMAND} -DNPM=${BODYFIT_NPM_EXECUTABLE} -DDIR=${validator_dir}
            -DVERSION=${BODYFIT_GLTF_VALIDATOR_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_gltf_validator.cmake)
  set_tests_properties(io/install_gltf_validator PROPERTIES FIXTURES_SETUP gltf_validator TIMEOUT 180)
  set_tests_properties(io/gltf_validator_test PROPERTIES FIXTURES_REQUIRED gltf_validator)
endif()

# three.js's GLTFLoader under Node.js (load_glb_three.mjs): npm package three, installed into the
# build tree by the fixture io/install_threejs like the validator; skips without Node.js or it.
set(BODYFIT_THREEJS_VERSION "0.187.0")
set(threejs_dir "${CMAKE_BINARY_DIR}/threejs")
bodyfit_add_test(NAME io/threejs_loader_test SRCS threejs_loader_test.cc
  LINK_LIBS bodyfit_io bodyfit_motion nlohmann_json::nlohmann_json)
target_compile_definitions(io_threejs_loader_test PRIVATE
  BODYFIT_NODE="${BODYFIT_NODE_EXECUTABLE}"
  BODYFIT_THREEJS_DIR="${threejs_dir}"
  BODYFIT_THREEJS_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/load_glb_three.mjs")
if(BODYFIT_NODE_EXECUTABLE AND BODYFIT_NPM_EXECUTABLE)
  add_test(NAME io/install_threejs
    COMMAND ${CMAKE_COMMAND} -DNPM=${BODYFIT_NPM_EXECUTABLE} -DDIR=${threejs_dir} -DPACKAGE=three
            -DVERSION=${BODYFIT_THREEJS_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_gltf_validator.cmake)
  set_tests_properties(io/install_threejs PROPERTIES FIXTURES_SETUP threejs TIMEOUT 180)
  set_tests_properties(io/threejs_loader_test PROPERTIES FIXTURES_REQUIRED threejs)
endif()

# Blender headless import (tools/blender/import_glb.py); skips where Blender is not installed.
find_program(BODYFIT_BLENDER_EXECUTABLE blender)
if(NOT BODYFIT_BLENDER_EXECUTABLE)
  set(BODYFIT_BLENDER_EXECUTABLE "")
endif()
bodyfit_add_test(NAME io/blender_import_test SRCS blender_import_test.cc
  LINK_LIBS bodyfit_io bodyfit_fit nlohmann_json::nlohmann_json)
target_compile_definitions(io_blender_import_test PRIVATE
  BODYFIT_BLENDER="${BODYFIT_BLENDER_EXECUTABLE}"
  BODYFIT_BLENDER_SCRIPT="${PROJECT_SOURCE_DIR}/tools/blender/import_glb.py")

bodyfit_add_test(NAME io/init_params_test SRCS init_params_test.cc LINK_LIBS bodyfit_io libzip::zip)

# The fit JSON of an SMPL-family .npz model against a numpy forward pass written from smplx's
# documented lbs (pytest, BODYFIT_TEST_PYTHON: tests/CMakeLists.txt).
if(BODYFIT_HAVE_PYTEST)
  add_test(NAME io/smplx_convention_test
           COMMAND ${BODYFIT_TEST_PYTHON} -m pytest -q -s -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/smplx_convention_test.py)
  set_tests_properties(io/smplx_convention_test PROPERTIES TIMEOUT 300
    ENVIRONMENT "BODYFIT_BINARY=$<TARGET_FILE:bodyfit>;PYTHONDONTWRITEBYTECODE=1")
endif()
bodyfit_add_test(NAME io/viewer_page_test SRCS viewer_page_test.cc LINK_LIBS bodyfit_io)
