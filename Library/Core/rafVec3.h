// Minimal 3-vector arithmetic for the RAF core. Kept tiny on purpose: the core must not depend
// on VTK so that unit tests and the in-situ path can drive it directly.
#ifndef rafVec3_h
#define rafVec3_h

#include <cmath>

namespace raf
{
struct Vec3
{
  double x = 0, y = 0, z = 0;
  Vec3() = default;
  Vec3(double a, double b, double c) : x(a), y(b), z(c) {}
  explicit Vec3(const double v[3]) : x(v[0]), y(v[1]), z(v[2]) {}
  double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return { a.x + b.x, a.y + b.y, a.z + b.z }; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return { a.x - b.x, a.y - b.y, a.z - b.z }; }
inline Vec3 operator*(double s, const Vec3& a) { return { s * a.x, s * a.y, s * a.z }; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
  return { a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x };
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(const Vec3& a) { return (1.0 / norm(a)) * a; }
}

#endif
