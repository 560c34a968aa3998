#pragma once
// The vehicle language: a model written as named parameters, bodies, masses, connections and
// wheelset contacts ([model] type = vehicle). Every connection acts on a relative motion that
// is a linear combination of DOFs (and track inputs) through lever arms, and its force enters
// the equations by virtual work, so nobody writes a force distribution by hand. The result is
// the ordinary one-model-two-faces form (M, C, K, elements, inputs): every analysis runs on it.
//
//   [parameters]        V = 100  # ft/s, speed       W = 30000   f33 = f11 * (W/15000)^(2/3)
//   [body.NAME]         dofs = y_w, psi_w            mass = M_w, I_wz
//   [inertia.NAME]      mass = 2*M_B                 motion = y_C + h2*phi_C
//   [connection.NAME]   kind = linear | any element kind; z = ..., zdot = ..., on = ...;
//                       linear: k, c; an element: its own parameters (expressions)
//   [wheelset.NAME]     lateral = ..., yaw = ..., rail = INPUT; creep f11 (f12, f22) f33;
//                       a, r0, W, delta0; lambda (a1, Delta1) or geometry = FILE; flange_K, flange_delta
//                       (a key left out takes the parameter of the same name, when there is one)
//
// Entries must be affine in the continuation parameter p and 1/p (speed enters creep damping
// as 1/V, axle delays as L/V); the assembly checks that at further values and names any entry
// or element parameter that is not.
#include "dfcont/io/case_file.hpp"
#include "dfcont/model/model.hpp"

namespace dfcont::models {

// The model with its builder (any base parameter can be changed or continued).
model::Model vehicle_model(io::CaseConfig& cfg);

}  // namespace dfcont::models
