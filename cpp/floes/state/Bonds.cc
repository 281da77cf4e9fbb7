#include "floes/state/Bonds.h"

#include <limits>

namespace floes {

void Bonds::add(Id gi, Id gj, int t, double thickness, double time) {
  i.push_back(std::min(gi, gj));
  j.push_back(std::max(gi, gj));
  type.push_back(t);
  h.push_back(thickness);
  created.push_back(time);
  for (auto* v : {&fn, &ft, &fz, &mtw, &mbt, &mbz}) v->push_back(0.0);
  result.resize(result.size() + kBondResults, 0.0);
  intact.push_back(1);
  failed.push_back(std::numeric_limits<double>::quiet_NaN());
  mode.push_back(0);
  failing.push_back(0);
  a.push_back(0);
  b.push_back(0);
  for (auto* v : {&kSn, &kSt, &kJ, &kIx, &kIz, &invS, &RJ, &hIx, &RIz, &lfrac}) v->push_back(0.0);
}

size_t Bonds::intact_count() const {
  size_t c = 0;
  for (auto v : intact) c += v;
  return c;
}

}  // namespace floes
