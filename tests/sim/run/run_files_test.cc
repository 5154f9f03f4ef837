// Tests sim/run/run_files.h's resume state (--resume must refuse a state.txt cut mid-word, or
// arbitrary text): StateText round-trips exactly; every damaged, cut, edited or foreign file is
// refused with a message naming the file (and the line when known); a v1 state (no checksum) is
// refused with the advice to rerun with --force.
#include "sim/run/run_files.h"

#include <cstdio>

#include "voxel/support/hash.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

std::vector<StepRecord> Steps() {
  std::vector<StepRecord> steps;
  for (int k = 0; k < 3; ++k) {
    StepRecord s;
    s.step_value = -0.1 + 0.1 * k;
    s.measures.feasible = k != 1;
    for (int d = 0; d < kNumDofs; ++d) s.measures.pose[d] = 0.1 * d + k / 3.0;
    s.measures.y_contact_mm = 1.0 / 3 + k;
    s.measures.y_noncontact_mm = 2.0 / 3;
    s.measures.D_mm = M_PI;
    s.measures.volume_mm3 = 2.5;
    s.measures.area_mm2 = 1e-7;
    s.measures.f = 123.456;
    s.measures.overlap_evaluations = 40 + k;
    s.seconds = 0.01;
    s.iterations = k;
    s.evaluations = 10 * k;
    s.stop_reason = k == 1 ? StepStop::kInfeasible : StepStop::kConverged;
    s.decision = k == 1 ? StepDecision::kNone : StepDecision::kWarmStart;
    steps.push_back(s);
  }
  return steps;
}

std::string ErrorOf(const std::string& text) {
  Expected<std::vector<StepRecord>> r = ParseStateText(text, "run/state.txt");
  return r.ok() ? "(no error)" : r.error().ToString();
}

TEST(RunState, RoundTripsExactly) {
  const std::vector<StepRecord> steps = Steps();
  const std::string text = StateText(steps);
  Expected<std::vector<StepRecord>> back = ParseStateText(text, "state.txt");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ASSERT_EQ(back->size(), steps.size());
  for (size_t k = 0; k < steps.size(); ++k) {
    const StepRecord& a = steps[k];
    const StepRecord& b = (*back)[k];
    EXPECT_EQ(a.step_value, b.step_value);
    EXPECT_EQ(a.measures.feasible, b.measures.feasible);
    EXPECT_EQ(a.measures.pose, b.measures.pose);
    EXPECT_EQ(a.measures.y_contact_mm, b.measures.y_contact_mm);
    EXPECT_EQ(a.measures.D_mm, b.measures.D_mm);
    EXPECT_EQ(a.measures.f, b.measures.f);
    EXPECT_EQ(a.measures.overlap_evaluations, b.measures.overlap_evaluations);
    EXPECT_EQ(a.evaluations, b.evaluations);
    EXPECT_EQ(a.stop_reason, b.stop_reason);
    EXPECT_EQ(a.decision, b.decision);
  }
  EXPECT_TRUE(ParseStateText(StateText({}), "state.txt").ok());
  EXPECT_EQ(StateText(steps), text) << "deterministic";
}

TEST(RunState, EveryCutIsRefused) {
  const std::string text = StateText(Steps());
  // Cut at every byte: no prefix is accepted (the checksum line is last and covers all before it).
  for (size_t n = 0; n < text.size(); ++n)
    EXPECT_NE(ErrorOf(text.substr(0, n)), "(no error)") << "cut at byte " << n;
}

TEST(RunState, EditsAndForeignTextAreRefused) {
  const std::string text = StateText(Steps());
  // One changed byte anywhere before the checksum line (a digit of a number, a word).
  const size_t second_line = text.find('\n') + 1;
  std::string edited = text;
  edited[second_line + 3] = edited[second_line + 3] == '1' ? '2' : '1';
  EXPECT_EQ(ErrorOf(edited),
            "run/state.txt: checksum mismatch: the file was changed or cut short; rerun with --force instead of --resume");
  EXPECT_EQ(ErrorOf("hello world\n"),
            "run/state.txt:1: not a jointsynth run state: expected the first line '# jointsynth run state v2'");
  EXPECT_EQ(ErrorOf(""), "run/state.txt:1: not a jointsynth run state: expected the first line '# jointsynth run state v2'");
  EXPECT_EQ(ErrorOf("# jointsynth run state v2\n0x0p+0 1\n"),
            "run/state.txt: no checksum line at the end (cut short?); rerun with --force instead of --resume");
}

TEST(RunState, OldStatesWithoutAChecksumSayToRerunWithForce) {
  EXPECT_EQ(ErrorOf("# jointsynth run state v1\n"),
            "run/state.txt:1: a run state from an older jointsynth, without a checksum, so it cannot be checked; "
            "rerun with --force instead of --resume (the run starts again)");
}

TEST(RunState, FieldsAreValidatedEvenWithAGoodChecksum) {
  // A well-formed file whose checksum matches its (bad) content: the fields are still checked.
  // An unknown stop_reason word, with the checksum recomputed over the edited text.
  std::vector<StepRecord> steps = Steps();
  std::string text = StateText(steps);
  const size_t word = text.find(" converged ");
  ASSERT_NE(word, std::string::npos);
  text.replace(word, 11, " Converged! ");
  const size_t last = text.rfind('\n', text.size() - 2) + 1;
  char checksum[24];
  std::snprintf(checksum, sizeof checksum, "%016llx", static_cast<unsigned long long>(Fnv1a64(text.substr(0, last))));
  text = text.substr(0, last) + "# checksum fnv1a64 " + checksum + "\n";
  EXPECT_EQ(ErrorOf(text), "run/state.txt:2: stop_reason: unknown value 'Converged!'");
  steps = Steps();
  steps[2].evaluations = -3;
  EXPECT_EQ(ErrorOf(StateText(steps)), "run/state.txt:4: malformed count (expected an integer >= 0)");
  steps = Steps();
  steps[1].measures.f = NAN;
  EXPECT_EQ(ErrorOf(StateText(steps)), "run/state.txt:3: malformed number");
}

TEST(RunState, SealAppendsTheFnv1aChecksumLine) {
  // FNV-1a 64 test vectors (Fowler, Noll, Vo): "" -> cbf29ce484222325, "a" -> af63dc4c8601ec8c.
  EXPECT_EQ(SealStateText(""), "# checksum fnv1a64 cbf29ce484222325\n");
  EXPECT_EQ(SealStateText("a"), "a# checksum fnv1a64 af63dc4c8601ec8c\n");
  // StateText is the header and the lines, sealed.
  const std::string text = StateText(Steps());
  const size_t last = text.rfind('\n', text.size() - 2) + 1;
  EXPECT_EQ(SealStateText(text.substr(0, last)), text);
  EXPECT_EQ(text.substr(0, text.find('\n')), kStateHeaderLine);
  // A sealed header with no lines is an empty state.
  const Expected<std::vector<StepRecord>> empty =
      ParseStateText(SealStateText(std::string(kStateHeaderLine) + "\n"), "run/state.txt");
  ASSERT_TRUE(empty.ok()) << empty.error().ToString();
  EXPECT_TRUE(empty->empty());
}

}  // namespace
}  // namespace jointsynth
