# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.18)
project(bodyfit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BODYFIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(BODYFIT_BUILD_TOOLS "Build the offline asset tools and benchmarks" ON)

option(BODYFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BODYFIT_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
# CI builds with it (.ci/run: make test CMAKE_FLAGS=-DBODYFIT_WERROR=ON); off by default so that a
# newer compiler's new warning does not stop a user's build.
option(BODYFIT_WERROR "Treat compiler warnings as errors" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(BODYFIT_WERROR)
  add_compile_options(-Werror)
endif()
# Under ASan, Eigen stops trusting malloc's 16-byte alignment (__SANITIZE_ADDRESS__) and switches to
# its own aligned malloc/free, which does not match the prebuilt Ceres: a matrix allocated inside
# libceres and freed in our code (GradientChecker::ProbeResults) is then a false heap overflow. glibc's
# and ASan's malloc are both 16-byte aligned on x86-64, so keep Eigen on plain malloc like Ceres.
if(BODYFIT_SANITIZE OR BODYFIT_FUZZ)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(BODYFIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets (fuzz/, clang only; `make fuzz`): coverage and sanitizers on all the code.
if(BODYFIT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
# libzip through pkg-config: Debian's libzip CMake config also demands the zipcmp/zipmerge/ziptool
# binaries, which are separate packages that the library does not need.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
add_library(libzip::zip ALIAS PkgConfig::LIBZIP)
find_package(Ceres REQUIRED)
# Only core and imgproc (Mat, drawing, resizing). No imgcodecs: Debian builds it with GDAL, GDCM,
# poppler and HDF5, which made every run load 159 shared libraries (issue 15); images are read and
# written through the libraries below (lib/bodyfit/render/image_io.h). Debian's OpenCV config
# defines imported targets (opencv_core, opencv_imgproc) that carry their include paths; link those.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(JPEG REQUIRED)   # JPEG::JPEG (libjpeg62-turbo)
find_package(PNG REQUIRED)    # PNG::PNG
find_package(TIFF REQUIRED)   # TIFF::TIFF
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET GLOBAL libwebp)      # no CMake config in Debian 12
pkg_check_modules(LIBEXIF REQUIRED IMPORTED_TARGET GLOBAL libexif)   # EXIF orientation of JPEG/PNG
# Debian's libtinygltf-dev ships tinygltf as a shared library (target TinyGLTF::TinyGLTF) that
# already holds the implementation: no TINYGLTF_IMPLEMENTATION in our sources.
find_package(TinyGLTF REQUIRED)

# The Python module `bodyfit` (python/, README "Python"): on where pybind11 and the Python headers
# are found. Off in the sanitizer and fuzzing builds: an instrumented module cannot be loaded into
# Debian's uninstrumented python3 without preloading the sanitizer runtime. Debian's interpreter
# unless -DPython3_EXECUTABLE says otherwise (pip install . passes the venv's).
set(BODYFIT_PYTHON_DEFAULT OFF)
if(NOT BODYFIT_SANITIZE AND NOT BODYFIT_FUZZ)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(BODYFIT_PYTHON_DEFAULT ON)
  endif()
endif()
option(BODYFIT_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ${BODYFIT_PYTHON_DEFAULT})

set(BODYFIT_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")
get_filename_component(BODYFIT_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)
include(GNUInstallDirs)

add_subdirectory(lib)
add_subdirectory(app)
if(BODYFIT_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install build --prefix P: P/bin/bodyfit, the assets it loads in P/share/bodyfit/ (found
# relative to the binary, core/asset_paths.h), the library's headers in P/include/bodyfit/ and its
# static libraries in P/lib/ (README "Installing"; tested by tests/app/install_test.cmake).
install(DIRECTORY assets/body_model assets/prior assets/lifter DESTINATION ${CMAKE_INSTALL_DATADIR}/bodyfit)
install(DIRECTORY lib/bodyfit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(TARGETS bodyfit_core bodyfit_model bodyfit_keypoints bodyfit_fit bodyfit_prior bodyfit_motion bodyfit_io
                bodyfit_render
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(BODYFIT_BUILD_TOOLS)
  add_subdirectory(tools)
elseif(BODYFIT_BUILD_TESTS)
  # tests/train and tests/motion test libraries of two tools (the trainers, the pose-set sources):
  # build those here too, so that those tests also run where the tools are off (`make test-asan`).
  add_subdirectory(tools/train_posendf)
  add_subdirectory(tools/build_pose_set)
endif()
if(BODYFIT_FUZZ)
  add_subdirectory(fuzz)
endif()
if(BODYFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
