// parvo/vec3.h — a 3-vector of doubles for solid-texture space (points, axes, footprints).
//
//   parvo::Vec3 p{1, 2, 3};  double d = parvo::dot(p, parvo::normalize(axis));
//
// Double precision on purpose: solid textures are evaluated at |p| up to 1e12, where float
// positions would already be 2^17 apart.
#pragma once
#include <cmath>

namespace parvo {

struct Vec3 {
    double x = 0, y = 0, z = 0;
    double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    bool operator==(const Vec3&) const = default;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3 operator*(Vec3 a, double s) { return s * a; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double length(Vec3 a) { return std::sqrt(dot(a, a)); }  // sqrt is correctly rounded
inline Vec3 normalize(Vec3 a) {
    const double l = length(a);
    return l > 0 ? (1.0 / l) * a : a;
}

}  // namespace parvo
