// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// \file
/// Named metric fields for trying the mesher and for the built-in test and benchmark cases, scaled
/// to the domain they are used on. D is the diagonal of the domain's bounding box.
///
/// - iso:      isotropic, h = D / 50;
/// - aniso:    constant anisotropic, radii D / 15 along x and D / 150 along y (10:1);
/// - rotated:  the same radii, with the major axis turning by half a turn across the domain in x;
/// - layer:    a shear layer along the horizontal line through the domain's centre: radius
///             h_n = D / 2000 + 0.2 d across it (d the distance to the line), D / 40 along it;
/// - front:    a curved front, the circle of radius D / 5 around the centre: h_n = D / 1000 + 0.2 d
///             across it, D / 50 along it;
/// - wall:     a boundary layer on the inner boundary (the segments with marker 2, e.g. the airfoil
///             of naca0012; all segments if there are none): h_n = D / 3000 + 0.15 d normal to the
///             nearest wall segment, D / 60 along it.
/// All presets are smooth enough for alpha = 0.3 away from the kinks of d; the control spacing
/// smooths the rest.

#include <memory>
#include <string_view>
#include <vector>

#include "bitemesh/core/domain/domain.hpp"
#include "bitemesh/core/fields/metric_field.hpp"

namespace bitemesh {

std::vector<std::string_view> builtin_metric_names();

/// \throws InvalidInput for an unknown name.
std::unique_ptr<MetricField> builtin_metric(std::string_view name, const Domain& domain);

}  // namespace bitemesh
