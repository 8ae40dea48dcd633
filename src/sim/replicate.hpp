// SPDX-License-Identifier: GPL-3.0-or-later
// A state copied n times along its one periodic axis, the period n times longer: the scene that
// `demcal export --replicate n` hands to LIGGGHTS, so that demcal can be timed (and its drainage
// compared) on exactly that scene (`demcal bench --replicate n`).
//
// Positions are first wrapped into the period (with x_origin, so displacements are unchanged);
// copy k of a particle sits k periods further along the axis, with the same velocity and spin.
// Plates that span the period (and holes that span such a plate) and sinks that span the axis grow
// with it. The neighbour list is rebuilt, so every contact starts afresh. Refused, with the reason:
// no or several periodic axes, planes across the axis, cylinders, plates not aligned with it or
// not spanning the period.
#pragma once
#include "sim/simulation.hpp"

namespace demcal {

Simulation replicate_periodic(const Simulation& sim, int n);

}  // namespace demcal
