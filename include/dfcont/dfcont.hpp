#pragma once
// dfcont's public API, one header per capability; each says what it computes and returns. A
// program includes this (or the one it needs) and links dfcont::dfcont. The headers below them
// (core, problems, simulation, elements, model) are installed because these use their types.
#include "dfcont/analysis/case.hpp"        // cases: load_case, read_case, case_key_docs
#include "dfcont/analysis/forced.hpp"      // forced response, jumps, fold curve and cusp
#include "dfcont/analysis/hunting.hpp"     // hunting loci, Ipopt critical speed, fold curves
#include "dfcont/analysis/random.hpp"      // statistical linearization, PSDs, sweeps
#include "dfcont/analysis/restart.hpp"     // restarts from a saved locus row
#include "dfcont/analysis/shooting.hpp"    // exact periodic orbits by shooting
#include "dfcont/analysis/simulate.hpp"    // forward simulation of the exact equations
#include "dfcont/analysis/validation.hpp"  // DF against exact orbits, ramps, Monte Carlo
#include "dfcont/io/record_writer.hpp"     // the one writer: CSV, JSON, SVG (+ PNG)
