#pragma once
// What the race NLP needs from a lap-time map: the smooth pieces of the epigraph form
// (63)-(65), each with value, gradient and Hessian in the map's four inputs
// (ΔE_f, ΔE_b, m, E_b,init), and the box of inputs the pieces are valid on.
//
//   T_lap = T_nom + ΔT_b,  T_nom >= nominal piece j (63),  ΔT_b >= 0, ΔT_b >= correction j (64)
//
// The fitted map of engine/map (LapTimeMap, eqs. 57-62) adapts to this interface through
// MapLapTimeModel; tests use analytic convex models whose race optimum is known in closed form.
#include <array>
#include <memory>

#include "engine/map/lap_time_map.hpp"
#include "engine/map/map_point.hpp"

namespace pitwall::engine {

inline constexpr int kMaxLapPieces = 4;

struct LapPieces {
  int nominal_count = 0;     // pieces of T_nom, >= 1
  int correction_count = 0;  // pieces of ΔT_b besides 0, >= 0
  std::array<PieceEval, kMaxLapPieces> nominal;
  std::array<PieceEval, kMaxLapPieces> correction;

  double nominal_s() const;     // max over the nominal pieces (58)
  double correction_s() const;  // max{0, corrections} (62)
  double lap_time_s() const { return nominal_s() + correction_s(); }
};

class LapTimeModel {
 public:
  virtual ~LapTimeModel() = default;
  // Fixed for a model (they fix the NLP's sparsity): 1..kMaxLapPieces and 0..kMaxLapPieces.
  virtual int nominal_pieces() const = 0;
  virtual int correction_pieces() const = 0;
  // All pieces at `in` with derivatives in SI units (s, s/J, s/kg, ...).
  virtual void evaluate(const MapInput& in, LapPieces& out) const = 0;
  // The inputs the model is valid on; the race NLP keeps every lap inside by bounds.
  virtual const MapRanges& ranges() const = 0;

  double lap_time_s(const MapInput& in) const;
};

using LapTimeModelPtr = std::shared_ptr<const LapTimeModel>;

// The fitted map of §V: nominal pieces N1, N2 (58); correction pieces ΔT_lower, ΔT_upper
// (59)-(61), only those enabled (a disabled correction never wins the max in (62)).
class MapLapTimeModel final : public LapTimeModel {
 public:
  explicit MapLapTimeModel(LapTimeMap map);  // throws InputError for malformed networks

  int nominal_pieces() const override { return 2; }
  int correction_pieces() const override { return corrections_; }
  void evaluate(const MapInput& in, LapPieces& out) const override;
  const MapRanges& ranges() const override { return map_.ranges; }
  const LapTimeMap& map() const { return map_; }

 private:
  LapTimeMap map_;
  int corrections_ = 0;
  std::array<int, 2> enabled_{};  // 0: lower, 1: upper; the first corrections_ are used
};

LapTimeModelPtr make_map_model(LapTimeMap map);

}  // namespace pitwall::engine
