// The external forcing (drag, wind and current fields, Coriolis, waves: Forcing.h) as a force
// component (ForceComponent.h): no pair stage; in the gather it adds each grain's external force
// to the block's sums of pair forces, so that the forces are written once per evaluation.
#pragma once

#include "floes/ForceComponent.h"
#include "floes/forcing/Forcing.h"

namespace floes {

class ExternalForcing final : public ForceComponent {
 public:
  const char* name() const override { return "forcing"; }
  ForceKind kind() const override { return ForceKind::External; }

  Forcing& forcing() { return forcing_; }
  const Forcing& forcing() const { return forcing_; }

  void compute(const ForceContext&) override {}
  void prepare_gather(const ForceContext& ctx) override {
    active_ = forcing_.any() && ctx.grains.size() > 0;
    if (active_) forcing_.prepare(ctx.grains, ctx.time);
  }
  size_t scratch_size() const override { return active_ ? forcing_.scratch_size() : 0; }
  bool gather_block(const Grains& g, size_t i0, size_t m, double* scratch,
                    const GatherBlock& out) const override {
    if (!active_) return true;
    return forcing_.add_block(g, i0, m, scratch, out.fx, out.fy, out.mx, out.my, out.mz);
  }
  void finish_gather(const ForceContext& ctx, bool failed) override {
    if (failed) forcing_.report_uncovered(ctx.grains, ctx.time);
  }
  double fastest_rate(const Grains& g) const override { return forcing_.fastest_rate(g); }
  /// Only the waves' torque acts about horizontal axes (the drag terms are in-plane).
  bool tilts() const override { return forcing_.waves().active(); }

 private:
  Forcing forcing_;
  bool active_ = false;  // some term is set and there are grains (prepare_gather)
};

}  // namespace floes
