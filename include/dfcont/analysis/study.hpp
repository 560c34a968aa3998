#pragma once
// Studies (dfcont study STUDY.ini): one analysis of a base case over a grid of points. A study
// names the base case and the analysis, the grid ([grid]: a list of values per name, combined
// as a product or zipped), per-point values looked up in a table keyed by grid names
// (study.lookup) or derived by expressions ([derived], muParser), and the base-case keys each
// point sets ([set]: templates with {name}). Points run on threads (or MPI ranks); each writes
// its own outputs; a point whose outputs are complete is reused when the study is run again.
#include <functional>
#include <string>
#include <vector>

#include "dfcont/core/branch_record.hpp"
#include "dfcont/io/case_file.hpp"
#include "dfcont/io/output.hpp"

namespace dfcont::analysis {

struct StudyAxis {
  std::string name;
  std::vector<std::string> values;  // as written
};

struct Study {
  std::string path;      // the study file
  std::string base;      // base case (resolved)
  std::string analysis;  // hunting | forced | random | shoot
  bool zip = false;      // zip the axes instead of their product
  int threads = 0;       // 0: every core
  std::vector<StudyAxis> grid;
  std::string lookup;  // per-point table (resolved), "" for none
  std::vector<std::string> lookup_text;  // its text columns besides the grid names
  std::vector<std::pair<std::string, std::string>> derived, sets;  // name = expression, key = template
  std::vector<std::string> curves;  // families drawn: one curve per value of each
};
Study read_study(io::CaseConfig& cfg);

struct StudyPoint {
  int id = 0;
  std::vector<std::pair<std::string, std::string>> values;  // grid, looked-up and derived names
  std::vector<std::string> sets;                            // KEY=VALUE overrides of the base case
  std::string label;                                        // "profile=new gauge=56.5"
};
// Every point of the grid with its values and overrides; errors name the study file and point.
std::vector<StudyPoint> study_points(const Study& s);

// The analysis's record for the base case with `sets` (no I/O); the model's data files for
// provenance in `files`.
core::BranchRecord point_record(const std::string& analysis, const std::string& base, const std::vector<std::string>& sets,
                                std::vector<std::string>* files = nullptr);

struct PointOutcome {
  int id = 0;
  std::string status;  // ok | empty (nothing found) | failed (an error) | reused (complete from an earlier run)
  std::string reason;  // the error, or the branches' stop reasons
  std::string dir;     // the point's outputs, relative to the study's output directory
  double seconds = 0.0;
  std::vector<core::Scalar> results;  // the record's headline results
};

struct StudyRunOptions {
  int threads = 0;                           // 0: the study's, then every core
  std::function<bool(int id)> mine;          // which points this process runs (MPI ranks); all when empty
  bool quiet = false;
  std::string command_line;                  // the study's, for the points' provenance
};
// Runs (or reuses) the points this process owns into OUT/points/NNN; returns their outcomes.
std::vector<PointOutcome> run_study_points(const Study& s, const std::vector<StudyPoint>& points, const std::string& out,
                                           const StudyRunOptions& o);
// study.csv, study.json and the family plots for every point's outcome (one set, written together).
void write_study(const Study& s, const std::vector<StudyPoint>& points, const std::vector<PointOutcome>& outcomes,
                 const std::string& out, const io::Json& provenance);

// An outcome as JSON and back (MPI ranks send theirs to rank 0 this way).
io::Json outcome_json(const PointOutcome& o);
PointOutcome outcome_from_json(const io::Json::Native& j);

}  // namespace dfcont::analysis
