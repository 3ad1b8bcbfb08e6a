#pragma once
/// @file
/// The hard tests of a cell (what `navmc check` enforces and the report's verdict states), the
/// significance split over them, and the cell verdict. One list, one alpha split and one verdict
/// function serve `navmc analyze` (overview, cell sections, summary.json) and `navmc check`.
///
/// Outcomes: a test passes only if it was evaluated and its statistic is inside its bounds; a
/// test that could not be evaluated (no epoch with ok runs, no samples, too few runs) has no
/// verdict. A cell is
///  - "no verdict" when it has fewer than kMinOkRuns ok runs, or when no hard test failed but
///    some had no verdict;
///  - "inconsistent" when a hard test failed or (matched or not) a run diverged or failed;
///  - "consistent" when every hard test passed and every run is ok.
/// Cells that are not matched-model get the same verdict, but it is reported, never enforced.

#include "navmc/analysis/campaign_file.hpp"
#include "navmc/analysis/statistics.hpp"

#include <array>
#include <string>
#include <vector>

namespace navmc::analysis {

struct CellAnalysis;

enum class HardTestKind { kAnees, kBlockNees, kNis, kVarianceRatio, kMeanError, kCredibility, kWhiteness };

/// One hard test: its kind and, for block NEES, the NeesBlock; for whiteness, the innovation
/// kind (0 pseudorange, 1 pseudorange rate, 2 loosely coupled fix component).
struct HardTestId {
  HardTestKind kind = HardTestKind::kAnees;
  int index = 0;
};

/// The hard tests of one cell and the Bonferroni split of the cell's alpha over them.
struct HardTestPlan {
  std::vector<HardTestId> tests;
  double alpha_cell = 0.0;  ///< family-wise false-alarm probability of the cell
  double alpha_test = 0.0;  ///< alpha_cell / number of tests: each test's family-wise alpha
  int count() const { return static_cast<int>(tests.size()); }
};

/// Fewest ok runs for which a cell can have a verdict.
inline constexpr int kMinOkRuns = 2;

/// Innovation kinds in the file's order (`innovation_kinds`).
inline constexpr std::array<const char*, 3> kInnovationKindNames = {"pseudorange", "pseudorange_rate",
                                                                    "fix_component"};

/// The plan of a cell: ANEES; the NEES of each block the filter has (6 for 17 states, 5 without
/// the clock); the pooled NIS unless INS-only; the per-state variance ratio; the mean-error
/// t-test; Li-Zhao credibility when the file has per-run histories (store = "full"); innovation
/// whiteness of each kind the coupling produces (tight: pseudorange and pseudorange rate; loose:
/// fix components) when the file has whiteness data (GPS-epoch sums, or stored innovations),
/// except a kind of which the ok runs hold no accepted innovation while another kind has some
/// (the filter does not use that measurement).
/// @param[in] whiteness_samples accepted innovations per kind over the ok runs
/// @param[in] alpha_cell in (0, 1)
HardTestPlan plan_hard_tests(const CellInfo& cell, const std::array<long long, 3>& whiteness_samples,
                             double alpha_cell);

/// Display name: "ANEES (17 states)", "NEES position", "NIS (pooled ...)", "variance ratio",
/// "mean-error t-test", "Li-Zhao credibility", "whiteness pseudorange".
std::string hard_test_name(const HardTestId& id, const CellInfo& cell);
/// "NEES <block>" of block `block` of the cell's layout (its nees_blocks entry).
std::string block_nees_test_name(const CellInfo& cell, int block);

/// The kinds of hard test in plan order, as one sentence (for `navmc check --help`).
std::string hard_test_kinds_text();

enum class Outcome { kPass, kFail, kNoVerdict };
/// "pass" | "fail" | "no verdict".
const char* to_string(Outcome o);

struct HardTestResult {
  HardTestId id;
  std::string name;
  Outcome outcome = Outcome::kNoVerdict;
  /// Side of a failed chi-square test (optimistic / pessimistic); kConsistent for a pass and
  /// for the mean-error t-test (a bias has no side), kNoVerdict without a verdict.
  Verdict direction = Verdict::kNoVerdict;
  std::string detail;  ///< the failure, why there is no verdict, or how close a pass came
};

/// One failed hard test (or the run-status condition) of a cell.
struct Failure {
  std::string cell, test, detail;
};

enum class CellOutcome { kConsistent, kInconsistent, kNoVerdict };
/// "consistent" | "inconsistent" | "no verdict".
const char* to_string(CellOutcome o);

struct CellVerdict {
  CellOutcome outcome = CellOutcome::kNoVerdict;
  std::vector<HardTestResult> tests;  ///< one per planned test, plan order
  std::vector<Failure> failures;      ///< failed tests, then diverged/failed runs
  int failed = 0;                     ///< failed hard tests
  int no_verdict = 0;                 ///< hard tests without a verdict
  /// One line: "13 hard tests consistent", "3 of 13 hard tests failed", "no verdict (0 ok runs)",
  /// "no verdict: 1 of 13 hard tests could not be evaluated (Li-Zhao credibility)".
  std::string summary;
};

/// Evaluate the plan of an analysed cell (analyze_cell stores it as CellAnalysis::verdict).
CellVerdict cell_verdict(const CellAnalysis& a);

/// The failed hard tests of a cell and its run-status failure: `a.verdict.failures`.
const std::vector<Failure>& hard_test_failures(const CellAnalysis& a);

}  // namespace navmc::analysis
