// SPDX-License-Identifier: MIT
// The extension module bodyfit._bodyfit (python/bodyfit/__init__.py re-exports it; README "Python").
#include <glog/logging.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "bodyfit/core/error.h"
#include "convert.h"

namespace py = pybind11;

PYBIND11_MODULE(_bodyfit, m) {
  m.doc() = "bodyfit: fit a 3D human body (SMPL-like, 24 joints) to 2D keypoints; the body model, the\n"
            "Pose-NDF and GMM pose priors and the keypoint readers, with numpy arrays in and out.";
  m.attr("__version__") = BODYFIT_VERSION;
  // Ceres logs through glog; the fit reports Ceres' reasons itself (as the CLI does).
  FLAGS_minloglevel = google::GLOG_FATAL;
  // bodyfit::Error (bad input or data; its message names the file) -> bodyfit.Error.
  static py::exception<bodyfit::Error> error(m, "Error", PyExc_ValueError);
  error.doc() = "Bad input or data: the library's one-line message, naming the file and the problem.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const bodyfit::Error& e) {
      error(e.what());
    }
  });
  m.def(
      "assets",
      [] {
        const bodyfit::AssetPaths& a = bodyfit::python::ModuleAssets();
        py::dict d;
        d["dir"] = a.dir;
        d["source"] = a.source;
        d["body_model"] = a.body_model;
        d["posendf"] = a.posendf;
        d["posendf_open"] = a.posendf_open;
        d["gmm"] = a.gmm;
        d["gmm_open"] = a.gmm_open;
        d["lifter"] = a.lifter;
        return d;
      },
      "The assets folder in use and its files, as a dict (dir, source: how it was chosen, body_model,\n"
      "posendf, posendf_open, gmm, gmm_open, lifter): $BODYFIT_ASSETS, else the package's own assets/ (pip\n"
      "install), else the source tree's; $BODYFIT_MODEL, $BODYFIT_POSENDF, ... replace single files.");
  bodyfit::python::BindModel(m);
  bodyfit::python::BindPriors(m);
  bodyfit::python::BindKeypoints(m);
  bodyfit::python::BindFit(m);
}
