# SPDX-License-Identifier: MIT
# The page of `bodyfit view` (viewer_page.h): its own script and style (viewer/), and three.js r111
# with its GLTFLoader and OrbitControls from Debian's libjs-three, read here when the build is
# configured and compiled into the library (the generated viewer_scripts.cc), so the binary needs
# no other file at run time. Without them `bodyfit view` says which package is missing.
set(BODYFIT_THREEJS_DIR /usr/share/javascript/three CACHE PATH
    "three.js r111 for the bodyfit view page: three.min.js, examples/js/{loaders/GLTFLoader,controls/OrbitControls}.js (Debian's libjs-three)")
set(_viewer_inputs ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.css)
set(_three_files three.min.js examples/js/loaders/GLTFLoader.js examples/js/controls/OrbitControls.js)
set(_three_vars BODYFIT_THREE_JS BODYFIT_GLTF_LOADER_JS BODYFIT_ORBIT_CONTROLS_JS)
set(BODYFIT_THREE_MISSING "")
foreach(_file IN LISTS _three_files)
  if(NOT EXISTS ${BODYFIT_THREEJS_DIR}/${_file} AND BODYFIT_THREE_MISSING STREQUAL "")
    set(BODYFIT_THREE_MISSING "the viewer needs three.js r111 (Debian's libjs-three), which was not found when bodyfit was configured (no ${BODYFIT_THREEJS_DIR}/${_file}): apt install libjs-three, then configure and build bodyfit again")
  endif()
endforeach()
if(BODYFIT_THREE_MISSING STREQUAL "")
  set(BODYFIT_HAVE_THREEJS ON CACHE INTERNAL "")
  foreach(_file _var IN ZIP_LISTS _three_files _three_vars)
    list(APPEND _viewer_inputs ${BODYFIT_THREEJS_DIR}/${_file})
    file(READ ${BODYFIT_THREEJS_DIR}/${_file} ${_var})
  endforeach()
else()
  set(BODYFIT_HAVE_THREEJS OFF CACHE INTERNAL "")
  message(WARNING "bodyfit view: ${BODYFIT_THREE_MISSING}")
  foreach(_var IN LISTS _three_vars)
    set(${_var} "")
  endforeach()
endif()
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js BODYFIT_VIEWER_JS)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.css BODYFIT_VIEWER_CSS)
foreach(_var BODYFIT_VIEWER_JS BODYFIT_VIEWER_CSS ${_three_vars})
  string(FIND "${${_var}}" ")bfjs\"" _at)
  if(NOT _at EQUAL -1)
    message(FATAL_ERROR "${_var}: holds the raw string delimiter )bfjs\" of viewer_scripts.cc.in")
  endif()
endforeach()
configure_file(viewer_scripts.cc.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_scripts.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_viewer_inputs})

add_library(bodyfit_io STATIC camera_io.cc fit_json.cc gltf_animation.cc gltf_scene.cc gltf_writer.cc init_params.cc mesh_io.cc
  motion_io.cc params_json.cc viewer_page.cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_scripts.cc)
target_link_libraries(bodyfit_io
  PUBLIC bodyfit_fit bodyfit_model bodyfit_motion nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF)
