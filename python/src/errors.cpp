// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// afdmesh's typed errors (afd/core/errors.h) as Python exceptions: one class per C++
// class, in the same hierarchy, with the Location's parts as attributes.

#include "bindings.h"

#include <afd/core/errors.h>

#include <Python.h>

namespace afd_python
{
  namespace
  {
    /// The exception classes, created once at import (never freed: the module is not
    /// unloaded).
    struct Classes
    {
      PyObject *error, *input, *parse, *unclosed_loop, *intersection, *hole_outside, *duplicate_point,
          *non_finite, *size_field, *option, *contract, *budget;
    };
    Classes classes{};

    PyObject *make_class(py::module_ &m, const char *name, PyObject *base, const char *doc)
    {
      const std::string qualified = std::string("afdmesh.") + name;
      PyObject         *cls       = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base, nullptr);
      if (cls == nullptr)
        throw py::error_already_set();
      m.add_object(name, py::handle(cls)); // add_object takes its own reference
      return cls;
    }

    PyObject *make_class(py::module_ &m, const char *name, py::tuple bases, const char *doc)
    {
      return make_class(m, name, bases.ptr(), doc);
    }

    py::object optional_int(int v)
    {
      return v < 0 ? py::none() : py::object(py::int_(v));
    }

    py::object optional_point(const std::optional<afd::Point> &p)
    {
      return p ? py::object(py::make_tuple(p->x, p->y)) : py::none();
    }

    /// Raises `cls(e.what())` with the location as attributes.
    void raise_input(PyObject *cls, const afd::InputError &e)
    {
      py::object  exc     = py::reinterpret_steal<py::object>(PyObject_CallFunction(cls, "s", e.what()));
      const auto &loc     = e.location();
      exc.attr("reason")  = e.reason();
      exc.attr("file")    = loc.file.empty() ? py::none() : py::object(py::str(loc.file));
      exc.attr("line")    = optional_int(loc.line);
      exc.attr("loop")    = optional_int(loc.loop);
      exc.attr("segment") = optional_int(loc.segment);
      exc.attr("vertex")  = optional_int(loc.vertex);
      exc.attr("where")   = optional_point(loc.where);
      if (const auto *x = dynamic_cast<const afd::IntersectionError *>(&e))
        {
          exc.attr("other_segment") = optional_int(x->other_segment());
          exc.attr("crossing")      = py::make_tuple(x->crossing().x, x->crossing().y);
        }
      PyErr_SetObject(cls, exc.ptr());
    }
  } // namespace

  void init_errors(py::module_ &m)
  {
    Classes &c = classes;
    c.error    = make_class(m, "Error", PyExc_RuntimeError, "Base of every error afdmesh raises on purpose.");
    c.input = make_class(m, "InputError", py::make_tuple(py::handle(c.error), py::handle(PyExc_ValueError)),
                         "The input is wrong. The message says what and where; the attributes file, line, "
                         "loop, segment, vertex (int or None) and where ((x, y) or None) hold the location, "
                         "reason the message without it.");
    c.parse = make_class(m, "ParseError", c.input, "Malformed file: syntax, counts, unknown keys, numbers.");
    c.unclosed_loop = make_class(m, "UnclosedLoopError", c.input,
                                 "A loop that does not close, or has < 3 distinct vertices.");
    c.intersection  = make_class(m, "IntersectionError", c.input,
                                 "Two input segments cross or overlap; other_segment and crossing ((x, y)) "
                                  "say with which and where.");
    c.hole_outside = make_class(m, "HoleOutsideError", c.input, "A hole that lies outside every outer loop.");
    c.duplicate_point = make_class(m, "DuplicatePointError", c.input,
                                   "Two input points coincide (pass merge_duplicates=True to merge them).");
    c.non_finite      = make_class(m, "NonFiniteError", c.input, "NaN or infinite coordinates or sizes.");
    c.size_field =
        make_class(m, "SizeFieldError", c.input, "Zero, negative or non-finite h, bad density points.");
    c.option = make_class(m, "OptionError", c.input, "Bad option values or combinations.");
    c.contract =
        make_class(m, "ContractError", c.error,
                   "The calling program broke the library's contract (arrays of the wrong size...).");
    c.budget = make_class(m, "BudgetError", c.error, "An iteration or element budget ran out.");

    py::register_exception_translator([](std::exception_ptr p) {
      try
        {
          if (p)
            std::rethrow_exception(p);
        }
      // Most derived first.
      catch (const afd::ParseError &e)
        {
          raise_input(classes.parse, e);
        }
      catch (const afd::UnclosedLoopError &e)
        {
          raise_input(classes.unclosed_loop, e);
        }
      catch (const afd::IntersectionError &e)
        {
          raise_input(classes.intersection, e);
        }
      catch (const afd::HoleOutsideError &e)
        {
          raise_input(classes.hole_outside, e);
        }
      catch (const afd::DuplicatePointError &e)
        {
          raise_input(classes.duplicate_point, e);
        }
      catch (const afd::NonFiniteError &e)
        {
          raise_input(classes.non_finite, e);
        }
      catch (const afd::SizeFieldError &e)
        {
          raise_input(classes.size_field, e);
        }
      catch (const afd::OptionError &e)
        {
          raise_input(classes.option, e);
        }
      catch (const afd::InputError &e)
        {
          raise_input(classes.input, e);
        }
      catch (const afd::ContractError &e)
        {
          PyErr_SetString(classes.contract, e.what());
        }
      catch (const afd::BudgetError &e)
        {
          PyErr_SetString(classes.budget, e.what());
        }
      catch (const afd::Error &e)
        {
          PyErr_SetString(classes.error, e.what());
        }
    });
  }
} // namespace afd_python
