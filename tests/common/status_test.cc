// PGLOC_RETURN_IF_ERROR / PGLOC_ASSIGN_OR_RETURN: the error passes through
// unchanged, the expression is evaluated once, the value is moved.
#include "common/status.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pgloc {
namespace {

// Counts copies and moves, so a test can tell which one happened.
struct Counted {
  static int copies;
  static int moves;
  int value = 0;
  explicit Counted(int v) : value(v) {}
  Counted(const Counted& o) : value(o.value) { ++copies; }
  Counted(Counted&& o) noexcept : value(o.value) { ++moves; }
  Counted& operator=(const Counted& o) {
    value = o.value;
    ++copies;
    return *this;
  }
  Counted& operator=(Counted&& o) noexcept {
    value = o.value;
    ++moves;
    return *this;
  }
  static void Reset() { copies = moves = 0; }
};
int Counted::copies = 0;
int Counted::moves = 0;

StatusOr<int> IntOr(bool ok, int* calls) {
  ++*calls;
  if (!ok) return DataError("a.csv:7: column 'speed': not a number");
  return 42;
}

Status Fails(int* calls) {
  ++*calls;
  return NotFoundError("no such file: x.csv");
}

Status Passes(int* calls) {
  ++*calls;
  return Status::Ok();
}

Status TwoChecks(bool first_ok, int* calls, int* reached) {
  PGLOC_RETURN_IF_ERROR(first_ok ? Passes(calls) : Fails(calls));
  ++*reached;
  PGLOC_RETURN_IF_ERROR(Passes(calls));
  ++*reached;
  return Status::Ok();
}

TEST(ReturnIfError, ReturnsTheErrorUnchangedAndEvaluatesOnce) {
  int calls = 0;
  int reached = 0;
  const Status st = TwoChecks(false, &calls, &reached);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_EQ(st.message(), "no such file: x.csv");
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(reached, 0);
}

TEST(ReturnIfError, FallsThroughOnOk) {
  int calls = 0;
  int reached = 0;
  EXPECT_TRUE(TwoChecks(true, &calls, &reached).ok());
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(reached, 2);
}

// A caller's variable named like the macro's temporary is not shadowed.
Status ShadowCheck(const Status& st) {
  PGLOC_RETURN_IF_ERROR(st);
  return InvalidArgumentError("after");
}

TEST(ReturnIfError, ArgumentMayNameAnyVariable) {
  EXPECT_EQ(ShadowCheck(IoError("disk full")).message(), "disk full");
  EXPECT_EQ(ShadowCheck(Status::Ok()).message(), "after");
}

TEST(ReturnIfError, TakesAStatusOrsStatus) {
  auto f = []() -> Status {
    int calls = 0;
    const StatusOr<int> v = IntOr(false, &calls);
    PGLOC_RETURN_IF_ERROR(v.status());
    return Status::Ok();
  };
  EXPECT_EQ(f().code(), StatusCode::kDataError);
}

// The error of ASSIGN_OR_RETURN into a function returning Status.
Status SumInto(bool ok, int* out, int* calls) {
  PGLOC_ASSIGN_OR_RETURN(auto a, IntOr(true, calls));
  PGLOC_ASSIGN_OR_RETURN(int b, IntOr(ok, calls));
  *out = a + b;
  return Status::Ok();
}

TEST(AssignOrReturn, ErrorPassesThroughUnchanged) {
  int out = -1;
  int calls = 0;
  const Status st = SumInto(false, &out, &calls);
  EXPECT_EQ(st.code(), StatusCode::kDataError);
  EXPECT_EQ(st.message(), "a.csv:7: column 'speed': not a number");
  EXPECT_EQ(out, -1);  // nothing after the failing line ran
  EXPECT_EQ(calls, 2);
}

TEST(AssignOrReturn, ValueOnSuccessEachExpressionOnce) {
  int out = -1;
  int calls = 0;
  ASSERT_TRUE(SumInto(true, &out, &calls).ok());
  EXPECT_EQ(out, 84);
  EXPECT_EQ(calls, 2);
}

// Into a function returning a StatusOr of another type.
StatusOr<std::string> Describe(bool ok) {
  int calls = 0;
  PGLOC_ASSIGN_OR_RETURN(const int& v, IntOr(ok, &calls));
  return "v=" + std::to_string(v);
}

TEST(AssignOrReturn, ConstReferenceAndOtherReturnType) {
  const StatusOr<std::string> good = Describe(true);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, "v=42");
  const StatusOr<std::string> bad = Describe(false);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kDataError);
  EXPECT_EQ(bad.status().message(), "a.csv:7: column 'speed': not a number");
}

StatusOr<Counted> MakeCounted(int v) { return Counted(v); }

TEST(AssignOrReturn, MovesTheValueNeverCopies) {
  auto f = [](int* out) -> Status {
    Counted::Reset();
    StatusOr<Counted> source = MakeCounted(5);
    const int moves_before = Counted::moves;
    PGLOC_ASSIGN_OR_RETURN(Counted c, std::move(source));
    // One move out of `source` into the temporary, one into `c`.
    EXPECT_EQ(Counted::moves - moves_before, 2);
    *out = c.value;
    return Status::Ok();
  };
  int out = 0;
  ASSERT_TRUE(f(&out).ok());
  EXPECT_EQ(out, 5);
  EXPECT_EQ(Counted::copies, 0);
}

TEST(AssignOrReturn, MoveOnlyTypeIntoDeclaredVariable) {
  auto make = [](bool ok) -> StatusOr<std::unique_ptr<int>> {
    if (!ok) return IoError("cannot read");
    return std::make_unique<int>(7);
  };
  auto f = [&](bool ok, std::unique_ptr<int>* out) -> Status {
    PGLOC_ASSIGN_OR_RETURN(*out, make(ok));
    return Status::Ok();
  };
  std::unique_ptr<int> p;
  ASSERT_TRUE(f(true, &p).ok());
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(*p, 7);
  std::unique_ptr<int> q = std::make_unique<int>(1);
  EXPECT_EQ(f(false, &q).message(), "cannot read");
  EXPECT_EQ(*q, 1);  // untouched on error
}

TEST(AssignOrReturn, TypeWithACommaInParentheses) {
  auto f = [](std::pair<int, double>* out) -> Status {
    auto make = []() -> StatusOr<std::pair<int, double>> {
      return std::make_pair(3, 0.5);
    };
    PGLOC_ASSIGN_OR_RETURN((std::pair<int, double> p), make());
    *out = p;
    return Status::Ok();
  };
  std::pair<int, double> p{0, 0.0};
  ASSERT_TRUE(f(&p).ok());
  EXPECT_EQ(p.first, 3);
  EXPECT_DOUBLE_EQ(p.second, 0.5);
}

TEST(AssignOrReturn, TwoInOneScopeAndACommaInTheExpression) {
  auto f = [](std::vector<int>* out) -> Status {
    auto make = [](int a, int b) -> StatusOr<std::vector<int>> {
      return std::vector<int>{a, b};
    };
    PGLOC_ASSIGN_OR_RETURN(std::vector<int> x, make(1, 2));
    PGLOC_ASSIGN_OR_RETURN(std::vector<int> y, make(3, 4));
    *out = x;
    out->insert(out->end(), y.begin(), y.end());
    return Status::Ok();
  };
  std::vector<int> v;
  ASSERT_TRUE(f(&v).ok());
  EXPECT_EQ(v, (std::vector<int>{1, 2, 3, 4}));
}

}  // namespace
}  // namespace pgloc
