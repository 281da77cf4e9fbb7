#include "floes/state/Bonds.h"

#include <limits>
#include <type_traits>

namespace floes {

void Bonds::add(Id gi, Id gj, int t, double thickness, double time) {
  if (!(std::min(gi, gj) >= 0 && std::max(gi, gj) <= std::numeric_limits<BondEnd>::max()))
    throw ParameterError(cat("bond between grain ids ", gi, " and ", gj,
                             ": ids run from 0 to ", std::numeric_limits<BondEnd>::max()));
  i.push_back(static_cast<BondEnd>(std::min(gi, gj)));
  j.push_back(static_cast<BondEnd>(std::max(gi, gj)));
  type.push_back(t);
  h.push_back(thickness);
  created.push_back(time);
  for (auto* v : {&fn, &ft, &fz, &mtw, &mbt, &mbz}) v->push_back(0.0);
  result.resize(result.size() + kBondResults, 0.0);
  tilt_result.resize(tilt_result.size() + kTiltResults, 0.0);
  intact.push_back(1);
  failed.push_back(std::numeric_limits<double>::quiet_NaN());
  mode.push_back(0);
  failing.push_back(0);
  a.push_back(0);
  b.push_back(0);
  row.push_back(static_cast<std::int32_t>(stored.size()));
  stored.push_back(static_cast<std::int32_t>(i.size() - 1));
  for (auto* v : {&kSn, &kSt, &kJ, &kIx, &kIz, &invS, &RJ, &hIx, &RIz, &lfrac}) v->push_back(0.0);
}

namespace {
template <class V>
void permute(V& v, const std::vector<size_t>& order) {
  V out(v.size());
  for (size_t q = 0; q < order.size(); ++q) out[q] = v[order[q]];
  v.swap(out);
}
}  // namespace

void Bonds::reorder(const std::vector<size_t>& order) {
  const size_t n = size();
  permute(i, order);
  permute(j, order);
  permute(type, order);
  permute(h, order);
  for (auto* v : {&fn, &ft, &fz, &mtw, &mbt, &mbz}) permute(*v, order);
  permute(failed, order);
  permute(intact, order);
  permute(mode, order);
  permute(failing, order);
  permute(row, order);
  const auto records = [&](auto& v, int width) {  // a record of `width` doubles per bond
    std::remove_reference_t<decltype(v)> out(v.size());
    for (size_t q = 0; q < n; ++q)
      for (int c = 0; c < width; ++c) out[width * q + c] = v[width * order[q] + c];
    v.swap(out);
  };
  records(result, kBondResults);
  records(tilt_result, kTiltResults);
  for (size_t q = 0; q < n; ++q) stored[row[q]] = static_cast<std::int32_t>(q);
}

size_t Bonds::intact_count() const {
  size_t c = 0;
  for (auto v : intact) c += v;
  return c;
}

}  // namespace floes
