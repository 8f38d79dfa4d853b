#pragma once
// numpy arrays in and out of the bindings. Inputs are float64 or float32 (others are cast
// to float64), any layout numpy can give contiguously; each is read once, into the
// library's own types (the only copy). Outputs are float64, new or the caller's `out=`
// array (checked: float64, C-contiguous, writeable, of the result's shape).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nearfield/error.h"
#include "nearfield/vec3.h"

namespace nearfield::python {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Array32 = py::array_t<float, py::array::c_style | py::array::forcecast>;
using Out = std::optional<py::array>;

inline std::string shape_of(const py::array& a) {
    std::string s = "shape (";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

// Any array-like (numpy array, list, ...) as a numpy array, without a copy when it is one.
inline py::array as_array(const py::object& o, const char* name) {
    py::array a = py::array::ensure(o);
    if (!a) {
        PyErr_Clear();
        throw InvalidArgument(name, "an array", py::str(py::type::of(o)).cast<std::string>());
    }
    return a;
}

// f(const T* data) on the array's values as float32 when it holds float32, else as float64.
template <typename F>
auto with_values(const py::array& a, F f) {
    if (py::isinstance<py::array_t<float>>(a)) return f(Array32::ensure(a).data());
    const Array d = Array::ensure(a);
    if (!d) throw py::error_already_set();
    return f(d.data());
}

// An (N, 3) array as Vec3s, with the name of the argument in the error.
inline std::vector<Vec3> vectors(const py::object& o, const char* name) {
    const py::array a = as_array(o, name);
    if (a.ndim() != 2 || a.shape(1) != 3)
        throw InvalidArgument(name, "an array of shape (N, 3)", shape_of(a));
    return with_values(a, [&](const auto* p) {
        std::vector<Vec3> v(std::size_t(a.shape(0)));
        for (std::size_t i = 0; i < v.size(); ++i)
            v[i] = {double(p[3 * i]), double(p[3 * i + 1]), double(p[3 * i + 2])};
        return v;
    });
}

// The same, each row finite (a call whose result a NaN or an infinity would make NaN).
inline std::vector<Vec3> finite_vectors(const py::object& o, const char* name) {
    auto v = vectors(o, name);
    for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i].x) || !std::isfinite(v[i].y) || !std::isfinite(v[i].z))
            throw InvalidArgument(name, "finite coordinates",
                                  "(" + message_number(v[i].x) + ", " + message_number(v[i].y) +
                                      ", " + message_number(v[i].z) + ") in row " +
                                      std::to_string(i));
    return v;
}

// Two (N, 3) arrays that go together (points and their directions or normals): the second
// must have as many rows as the first.
inline std::pair<std::vector<Vec3>, std::vector<Vec3>> paired_vectors(const py::object& a,
                                                                      const char* a_name,
                                                                      const py::object& b,
                                                                      const char* b_name) {
    auto va = vectors(a, a_name), vb = vectors(b, b_name);
    if (va.size() != vb.size())
        throw InvalidArgument(b_name, std::to_string(va.size()) + " rows, as " + a_name,
                              std::to_string(vb.size()));
    return {std::move(va), std::move(vb)};
}

// A 1-D array as doubles.
inline std::vector<double> values(const py::object& o, const char* name) {
    const py::array a = as_array(o, name);
    if (a.ndim() != 1) throw InvalidArgument(name, "a 1-D array", shape_of(a));
    return with_values(a, [&](const auto* p) { return std::vector<double>(p, p + a.shape(0)); });
}

// Rows of an (N, k) array as float64, checked.
inline Array rows(const py::object& o, py::ssize_t k, const char* name) {
    const py::array a = as_array(o, name);
    if (a.ndim() != 2 || a.shape(1) != k)
        throw InvalidArgument(name, "an array of shape (N, " + std::to_string(k) + ")",
                              shape_of(a));
    return Array::ensure(a);
}

// A new C-contiguous double array. (pybind11 2.10's array_t(count) could leave the stride 0,
// which numpy then reads as one value repeated: shapes and strides are explicit.)
inline py::array_t<double> new_array(std::vector<py::ssize_t> shape) {
    std::vector<py::ssize_t> strides(shape.size(), py::ssize_t(sizeof(double)));
    for (std::size_t a = shape.size(); a-- > 1;) strides[a - 1] = strides[a] * shape[a];
    return py::array_t<double>(shape, strides);
}

// Where a batched call writes: `out` when given (checked), else a new array.
inline py::array_t<double> output(const Out& out, std::vector<py::ssize_t> shape) {
    if (!out) return new_array(std::move(shape));
    const py::array& o = *out;
    std::string want = "shape (";
    for (std::size_t i = 0; i < shape.size(); ++i)
        want += (i ? ", " : "") + std::to_string(shape[i]);
    want += shape.size() == 1 ? ",)" : ")";
    bool same = std::size_t(o.ndim()) == shape.size();
    for (std::size_t i = 0; same && i < shape.size(); ++i)
        same = o.shape(py::ssize_t(i)) == shape[i];
    if (!same) throw InvalidArgument("out", "an array of " + want, shape_of(o));
    if (!py::isinstance<py::array_t<double>>(o))
        throw InvalidArgument("out", "dtype float64",
                              "dtype " + py::str(o.dtype()).cast<std::string>());
    if (!(o.flags() & py::array::c_style))
        throw InvalidArgument("out", "a C-contiguous array", "a strided view");
    if (!o.writeable()) throw InvalidArgument("out", "a writeable array", "a read-only one");
    return py::reinterpret_borrow<py::array_t<double>>(o);
}

// f(direction) for each row of an (N, 3) array, as a boolean array (N,).
template <typename F>
py::array_t<bool> each_direction(const py::object& directions, F f) {
    const auto d = vectors(directions, "directions");
    py::array_t<bool> out({py::ssize_t(d.size())}, {py::ssize_t(sizeof(bool))});
    for (std::size_t i = 0; i < d.size(); ++i) out.mutable_data()[i] = f(d[i]);
    return out;
}

inline void put(double* p, std::size_t i, Vec3 v) {
    p[3 * i] = v.x, p[3 * i + 1] = v.y, p[3 * i + 2] = v.z;
}

}  // namespace nearfield::python
