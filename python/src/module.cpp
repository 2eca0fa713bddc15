// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// The extension module afdmesh._afdmesh; the package afdmesh (afdmesh/__init__.py)
// wraps it with the documented signatures.

#include "bindings.h"

#include <afd/version.h>

PYBIND11_MODULE(_afdmesh, m)
{
  m.doc()               = "afdmesh's C++ library (see the package afdmesh for the documented interface)";
  m.attr("__version__") = afd::version_string();
  afd_python::init_errors(m);
  afd_python::init_mesh(m);
  afd_python::init_adaptive(m);
}
