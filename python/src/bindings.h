#pragma once
// What the binding files of nearfield._nearfield share: the docstrings (generated from the
// headers' /// comments, docstrings.h), the array helpers (arrays.h), and long calls run so
// that Ctrl-C stops them (interruptible).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "arrays.h"
#include "docstrings.h"
#include "nearfield/cancel.h"

namespace nearfield::python {
// A bool that takes True or False only (numpy's bool too), for settings fields: pybind11's
// own bool conversion takes any number by its truth value, so that `refine_s = 0.5` or a
// NaN would set it. Its signature reads `bool` (stubs, help()).
struct StrictBool {
    bool value = false;
};
}  // namespace nearfield::python

namespace pybind11::detail {
template <>
struct type_caster<nearfield::python::StrictBool> {
    PYBIND11_TYPE_CASTER(nearfield::python::StrictBool, const_name("bool"));
    bool load(handle src, bool /*convert*/) {
        if (src.ptr() == Py_True || src.ptr() == Py_False) {
            value.value = src.ptr() == Py_True;
            return true;
        }
        const std::string type = Py_TYPE(src.ptr())->tp_name;
        if (type != "numpy.bool_" && type != "numpy.bool") return false;
        value.value = PyObject_IsTrue(src.ptr()) == 1;
        return true;
    }
    static handle cast(nearfield::python::StrictBool b, return_value_policy, handle) {
        return handle(b.value ? Py_True : Py_False).inc_ref();
    }
};
}  // namespace pybind11::detail

namespace nearfield::python {

using namespace nearfield_docs;

// A docstring: the header's text (one source), then what the Python form adds (array
// shapes, defaults); kept for the module's lifetime.
const char* doc(const char* header, const char* python);

// Run f() (a long library call) without the GIL on a worker thread while this thread
// watches for signals: on Ctrl-C the call is cancelled (cancel.h: it stops within one
// progress step and writes nothing) and KeyboardInterrupt is raised once it has stopped.
// Errors of f() propagate as if it ran here.
template <typename F>
auto interruptible(F f) -> decltype(f()) {
    std::atomic<bool> cancel{false};
    std::optional<decltype(f())> result;
    std::exception_ptr error;
    std::mutex m;
    std::condition_variable cv;
    bool done = false, interrupted = false;
    {
        py::gil_scoped_release release;
        std::thread worker([&] {
            const CancelScope scope(cancel);
            try {
                result.emplace(f());
            } catch (...) {
                error = std::current_exception();
            }
            const std::lock_guard<std::mutex> lock(m);
            done = true;
            cv.notify_one();
        });
        std::unique_lock<std::mutex> lock(m);
        while (!cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) {
            if (interrupted) continue;
            lock.unlock();
            {
                // Runs Python's signal handlers (main thread only; elsewhere it does nothing).
                py::gil_scoped_acquire gil;
                if (PyErr_CheckSignals() != 0) interrupted = true;
            }
            if (interrupted) cancel = true;
            lock.lock();
        }
        lock.unlock();
        worker.join();
    }
    if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt the handler set
    if (error) std::rethrow_exception(error);
    return std::move(*result);
}

void bind_light_field(py::module_& m);
void bind_light_source(py::module_& m);
void bind_transform(py::module_& m);
void bind_progress(py::module_& m);
void bind_threads(py::module_& m);
void bind_settings(py::module_& m);
void bind_reports(py::module_& m);
void bind_conversion(py::module_& m);
void bind_ray_sets(py::module_& m);
void bind_walls(py::module_& m);  // after bind_light_field: it adds LightField.wall

}  // namespace nearfield::python

namespace nearfield::python {

// A bound struct whose data members are recorded as they are bound: its __repr__ lists
// them with their values, and keyword_init() gives it T(**fields) starting from T{} (the
// C++ defaults, declared in the header only).
template <typename T>
class Struct {
  public:
    Struct(py::module_& m, const char* name, const char* doc)
        : cls(m, name, doc), m_names(std::make_shared<std::vector<std::string>>()) {}

    // A bool field takes True or False only (numpy's bool too): pybind11's own conversion
    // would take any object by its truth value, so that `refine_s = 0.5` or a NaN set it.
    template <typename C, typename M>
    Struct& rw(const char* name, M C::*pm, const char* d) {
        if constexpr (std::is_same_v<M, bool>) {
            cls.def_property(
                name, [pm](const C& c) { return c.*pm; },
                [pm](C& c, StrictBool v) { c.*pm = v.value; }, d);
        } else {
            cls.def_readwrite(name, pm, d);
        }
        m_names->push_back(name);
        return *this;
    }
    template <typename C, typename M>
    Struct& ro(const char* name, M C::*pm, const char* d) {
        cls.def_readonly(name, pm, d);
        m_names->push_back(name);
        return *this;
    }
    template <typename Get>
    Struct& get(const char* name, Get g, const char* d) {
        cls.def_property_readonly(name, g, d);
        m_names->push_back(name);
        return *this;
    }
    template <typename Get, typename Set>
    Struct& get_set(const char* name, Get g, Set s, const char* d) {
        cls.def_property(name, g, s, d);
        m_names->push_back(name);
        return *this;
    }
    // T(**fields): T{} with the named fields set; an unknown name raises TypeError.
    Struct& keyword_init() {
        auto names = m_names;
        cls.def(py::init([names](const py::kwargs& kw) {
                    T t;
                    set_fields(py::cast(&t, py::return_value_policy::reference), *names, kw);
                    return t;
                }),
                "Starts from the C++ defaults; keyword arguments set fields by name.");
        return *this;
    }
    // __repr__, and the field names as the class's _fields (set_fields below reads them).
    // A field set to a value of the wrong type raises pybind11's TypeError with the field's
    // name in front: its own message names no field ("(): incompatible function arguments").
    Struct& repr() {
        auto names = m_names;
        cls.attr("_fields") = py::tuple(py::cast(*names));
        cls.def("__setattr__", [](const py::object& self, const py::str& name,
                                  const py::object& value) {
            if (PyObject_GenericSetAttr(self.ptr(), name.ptr(), value.ptr()) == 0) return;
            py::error_already_set e;
            if (!e.matches(PyExc_TypeError)) throw e;
            throw py::type_error(
                py::str(py::type::handle_of(self).attr("__name__")).cast<std::string>() + "." +
                name.cast<std::string>() + ": " + e.value().attr("__str__")().cast<std::string>());
        });
        cls.def("__repr__", [names](const py::object& self) {
            std::string s =
                py::str(py::type::handle_of(self).attr("__name__")).cast<std::string>() + "(";
            for (std::size_t i = 0; i < names->size(); ++i)
                s += (i ? ", " : "") + (*names)[i] + "=" +
                     py::repr(self.attr((*names)[i].c_str())).cast<std::string>();
            return s + ")";
        });
        return *this;
    }
    const std::vector<std::string>& names() const { return *m_names; }

    static void set_fields(const py::object& o, const std::vector<std::string>& names,
                           const py::dict& kw) {
        for (const auto& item : kw) {
            const std::string k = py::str(item.first).cast<std::string>();
            if (std::find(names.begin(), names.end(), k) == names.end()) {
                std::string all;
                for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
                throw py::type_error(
                    py::str(py::type::handle_of(o).attr("__name__")).cast<std::string>() +
                    " has no field '" + k + "' (fields: " + all + ")");
            }
            py::setattr(o, k.c_str(), item.second);
        }
    }

    py::class_<T> cls;

  private:
    std::shared_ptr<std::vector<std::string>> m_names;
};

// Keyword arguments onto the fields of `t`, a struct bound with Struct<T>(...).repr().
template <typename T>
void set_fields(T& t, const py::kwargs& kw) {
    const auto names = py::type::of<T>().attr("_fields").template cast<std::vector<std::string>>();
    Struct<T>::set_fields(py::cast(&t, py::return_value_policy::reference), names, kw);
}

}  // namespace nearfield::python
