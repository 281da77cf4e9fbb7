#include "floes/state/Grains.h"

#include "floes/Parameters.h"

namespace floes {

Id Grains::add(double px, double py, double radius, double thickness, int mat, double density,
               double ux, double uy, double o1, double o2, double o3) {
  require_finite(px, "position x");
  require_finite(py, "position y");
  // the ranges are the parameter table's (Parameters.cc, group "grain")
  static const Parameter& pr = parameter("grain", "radius");
  static const Parameter& ph = parameter("grain", "thickness");
  if (!pr.contains(radius)) pr.check(radius);
  if (!ph.contains(thickness)) ph.check(thickness);
  require_positive(density, "density", "kg/m^3");
  for (double v : {ux, uy}) require_finite(v, "velocity");
  for (double v : {o1, o2, o3}) require_finite(v, "omega");
  const Id gid = static_cast<Id>(index_of.size());
  const double mass = kPi * density * thickness * radius * radius;
  id.push_back(gid);
  material.push_back(mat);
  r.push_back(radius);
  h.push_back(thickness);
  m.push_back(mass);
  Ix.push_back(mass * (3 * radius * radius + thickness * thickness) / 12.0);  // Eq. 9
  Iz.push_back(0.5 * mass * radius * radius);
  x.push_back(px);
  y.push_back(py);
  vx.push_back(ux);
  vy.push_back(uy);
  wx.push_back(o1);
  wy.push_back(o2);
  wz.push_back(o3);
  tx.push_back(0.0);
  ty.push_back(0.0);
  phi.push_back(0.0);
  for (auto* f : {&fx, &fy, &mx, &my, &mz, &pfx, &pfy}) f->push_back(0.0);
  prescribed.push_back(-1);
  prescribed_omega.push_back(0);
  index_of.push_back(static_cast<Index>(id.size() - 1));
  return gid;
}

namespace {
template <class T>
void apply(GrainArray<T>& v, const std::vector<Index>& order, GrainArray<T>& scratch) {
  scratch.resize(v.size());
  for (size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}
}  // namespace

void Grains::permute(const std::vector<Index>& order) {
  GrainArray<double> sd;
  for (auto* v : {&r, &h, &m, &Ix, &Iz, &x, &y, &vx, &vy, &wx, &wy, &wz, &tx, &ty, &phi, &fx, &fy,
                  &mx, &my, &mz, &pfx, &pfy})
    apply(*v, order, sd);
  GrainArray<Id> si;
  apply(id, order, si);
  GrainArray<int> sn;
  apply(material, order, sn);
  apply(prescribed, order, sn);
  GrainArray<std::uint8_t> su;
  apply(prescribed_omega, order, su);
  for (size_t k = 0; k < id.size(); ++k) index_of[id[k]] = static_cast<Index>(k);
}

Index Grains::at(Id gid) const {
  // (the message is built only on failure: this runs once per bond end in bulk look-ups)
  if (!(gid >= 0 && gid < static_cast<Id>(index_of.size())))
    throw ParameterError(
        cat("grain id ", gid, " is unknown; ids run from 0 to ", index_of.size(), " - 1"));
  return index_of[gid];
}

}  // namespace floes
