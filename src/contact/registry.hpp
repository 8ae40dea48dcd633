// SPDX-License-Identifier: GPL-3.0-or-later
// The one table of contact models a config may name (`contact_model = "..."`). A row selects the
// code: its kernels are what the core's force pass calls (the SIMD block kernels for particle
// pairs and for walls, the per-contact law for tools and tests, the normal force for contact statistics), and its check
// refuses, when the config is read, an interaction that lacks what the law needs.
//
// How to add a model: write each new sub-model as a branch-free function of the numbers in
// lane.hpp in its own header (like cdt_rolling.hpp), compose the law as a struct in
// contact_law.hpp, add one row to the table in registry.cpp, and add tests in tests/contact/ that
// check it against closed-form or published values (the batch-vs-per-contact test picks the row up
// by itself) and a row in results/verification.md.
#pragma once
#include <string>
#include <vector>

#include "contact/contact_batch.hpp"
#include "contact/contact_law.hpp"

namespace demcal {

struct ContactModel {
  std::string name;                                // as written in a config
  std::string description;                         // one line for `demcal models` and error messages
  void (*batch)(ContactBatch&, int n, double dt);  // particle pairs, a block at a time
  void (*law_batch)(LawBatch&, int n, double dt);  // walls: the law alone, a block of formed geometries
  ContactResult (*contact)(const ContactGeometry&, const PairLaw&, double dt, ContactHistory&);  // walls, tools
  double (*normal_force)(const ContactGeometry&, const PairLaw&);  // statistics, force networks
  // InputError (naming `where`) when an interaction lacks a parameter the law needs, or gives one
  // it does not use.
  void (*check)(const Interaction&, const std::string& where);
};

const std::vector<ContactModel>& contact_models();
// Throws InputError listing the known names when `name` is not one of them.
const ContactModel& find_contact_model(const std::string& name);
// The default: the paper's law.
const ContactModel& default_contact_model();

}  // namespace demcal
