// Rotational inertias: what makes one non-physical, and the nearest valid
// one (docs/model.md, "Inertias as published"). Internal to stance_model.
#pragma once

#include <string>

#include "stance/core/types.hpp"

namespace stance::model {

/// x with four significant digits ("1e-06", "0.0004133").
std::string Num(double x);
/// A fraction as a percentage with four significant digits ("1.902 %").
std::string Percent(double fraction);

/// What makes the rotational inertia I (about the COM) non-physical, or ""
/// when it is positive semidefinite and obeys the triangle inequality (0.1 %
/// slack). `moments` gets the principal moments, ascending [kg·m²].
std::string InertiaDefect(const Matrix3& I, Vector3* moments);

/// The principal moments nearest to `lambda` (Euclidean) with every moment
/// >= floor and every λ_i + λ_j >= λ_k [kg·m²].
Vector3 NearestValidMoments(const Vector3& lambda, double floor);

}  // namespace stance::model
