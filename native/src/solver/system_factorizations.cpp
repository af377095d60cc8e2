#include "depict/solver/system_factorizations.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "cholmod_support.h"

namespace depict::solver {

using Kind = FactorizationError::Kind;

// Shared by both schemes: the analysed pattern and which systems are
// factored. Subclasses do the numeric work.
class SystemFactorizations::Backend {
 public:
  Backend(int systems, FactorizationScheme scheme) : factored_(static_cast<std::size_t>(systems), 0), scheme_(scheme) {}
  virtual ~Backend() = default;

  void analyze(const SparseMatrix& A) {
    if (A.rows() != A.cols()) {
      throw FactorizationError(Kind::kNotSquare, "SystemFactorizations::analyze: A is " + std::to_string(A.rows()) +
                                                     " x " + std::to_string(A.cols()));
    }
    if (!A.isCompressed()) throw std::invalid_argument("SystemFactorizations::analyze: A must be compressed");
    analyzed_ = false;
    std::fill(factored_.begin(), factored_.end(), 0);
    outer_.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
    inner_.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
    n_ = A.rows();
    do_analyze(A);
    analyzed_ = true;
  }

  bool analyzed_for(const SparseMatrix& A) const {
    return analyzed_ && A.isCompressed() && A.rows() == n_ && A.cols() == n_ &&
           static_cast<std::size_t>(A.nonZeros()) == inner_.size() &&
           std::equal(outer_.begin(), outer_.end(), A.outerIndexPtr()) &&
           std::equal(inner_.begin(), inner_.end(), A.innerIndexPtr());
  }

  void factorize(int k, const SparseMatrix& A) {
    check_system(k);
    if (!analyzed_) throw FactorizationError(Kind::kNotAnalyzed, "SystemFactorizations::factorize before analyze");
    if (!analyzed_for(A)) {
      throw FactorizationError(Kind::kPatternMismatch,
                               "SystemFactorizations::factorize: A's pattern differs from the analysed one");
    }
    factored_[static_cast<std::size_t>(k)] = 0;
    do_factorize(k, A);
    factored_[static_cast<std::size_t>(k)] = 1;
  }

  Eigen::MatrixXd solve(int k, const Eigen::Ref<const Eigen::MatrixXd>& B) const {
    check_system(k);
    if (!factored(k)) throw FactorizationError(Kind::kNotFactored, "SystemFactorizations::solve before factorize");
    if (B.rows() != n_) {
      throw FactorizationError(Kind::kSizeMismatch, "SystemFactorizations::solve: B has " + std::to_string(B.rows()) +
                                                        " rows, the systems " + std::to_string(n_));
    }
    return do_solve(k, B);
  }

  int systems() const { return static_cast<int>(factored_.size()); }
  FactorizationScheme scheme() const { return scheme_; }
  bool factorized(int k) const { return k >= 0 && k < systems() && factored(k); }
  Eigen::Index size() const { return analyzed_ ? n_ : 0; }

 protected:
  virtual void do_analyze(const SparseMatrix& A) = 0;
  virtual void do_factorize(int k, const SparseMatrix& A) = 0;
  virtual Eigen::MatrixXd do_solve(int k, const Eigen::Ref<const Eigen::MatrixXd>& B) const = 0;

 private:
  void check_system(int k) const {
    if (k < 0 || k >= systems()) {
      throw std::out_of_range("SystemFactorizations: system " + std::to_string(k) + " of " +
                              std::to_string(systems()));
    }
  }
  bool factored(int k) const { return factored_[static_cast<std::size_t>(k)] != 0; }

  std::vector<int> outer_, inner_;  // analysed pattern
  Eigen::Index n_ = 0;
  bool analyzed_ = false;
  std::vector<char> factored_;  // char, not bool: systems are factored on separate threads
  FactorizationScheme scheme_;
};

namespace {

// CHOLMOD with 32-bit indices: one cholmod_common per system (CHOLMOD is
// thread-safe across commons) and the analysis in a common of its own.
class SharedAnalysisBackend final : public SystemFactorizations::Backend {
 public:
  static constexpr const char* kName = "SystemFactorizations (CHOLMOD)";

  explicit SharedAnalysisBackend(int systems)
      : Backend(systems, FactorizationScheme::kSharedAnalysis), analysis_(std::make_unique<System>()) {
    for (int k = 0; k < systems; ++k) systems_.push_back(std::make_unique<System>());
  }

 protected:
  void do_analyze(const SparseMatrix& A) override {
    for (auto& s : systems_) s->drop_factor();
    analysis_->drop_factor();
    cholmod_sparse view = cholmod_support::lower_view(A);
    analysis_->factor = cholmod_analyze(&view, &analysis_->cholmod.common);
    if (!analysis_->factor) cholmod_support::fail(kName, "cholmod_analyze", analysis_->cholmod.common);
  }

  void do_factorize(int k, const SparseMatrix& A) override {
    System& s = *systems_[static_cast<std::size_t>(k)];
    s.drop_factor();
    s.factor = cholmod_copy_factor(analysis_->factor, &s.cholmod.common);
    if (!s.factor) cholmod_support::fail(kName, "cholmod_copy_factor", s.cholmod.common);
    try {
      cholmod_support::factorize(kName, cholmod_support::lower_view(A), s.factor, s.cholmod.common);
    } catch (...) {
      s.drop_factor();
      throw;
    }
  }

  Eigen::MatrixXd do_solve(int k, const Eigen::Ref<const Eigen::MatrixXd>& B) const override {
    System& s = *systems_[static_cast<std::size_t>(k)];
    if (B.cols() == 0) return Eigen::MatrixXd(B.rows(), 0);
    return cholmod_support::to_matrix(s.cholmod.solve(CHOLMOD_A, s.factor, cholmod_support::dense_view(B), kName),
                                      B.rows(), B.cols());
  }

 private:
  struct System {
    System() {
      cholmod_common& common = cholmod.common;
      // Supernodal LL^T at every size: its pivots must be positive (a
      // simplicial LDL^T would accept an indefinite matrix).
      common.supernodal = CHOLMOD_SUPERNODAL;
      // AMD only: METIS orders these systems with 3-5% less fill (9-14%
      // fewer flops) but its analysis costs about ten AMD analyses, paid
      // again for every new stroke (docs/performance.md).
      common.nmethods = 1;
      common.method[0].ordering = CHOLMOD_AMD;
    }
    ~System() {
      drop_factor();
    }
    System(const System&) = delete;
    System& operator=(const System&) = delete;
    void drop_factor() {
      if (factor) cholmod_free_factor(&factor, &cholmod.common);
    }
    cholmod_support::Common cholmod;
    cholmod_factor* factor = nullptr;
  };

  std::unique_ptr<System> analysis_;  // its factor is the symbolic one
  std::vector<std::unique_ptr<System>> systems_;
};

class PerSystemBackend final : public SystemFactorizations::Backend {
 public:
  explicit PerSystemBackend(int systems) : Backend(systems, FactorizationScheme::kPerSystem) {
    factorizations_.resize(static_cast<std::size_t>(systems));
  }

 protected:
  void do_analyze(const SparseMatrix& A) override {
    // Eigen's simplicial LDL^T up to 30k unknowns, CHOLMOD supernodal above.
    const FactorizationBackend backend = A.rows() <= 30000 ? FactorizationBackend::kEigenSimplicialLdlt
                                                           : FactorizationBackend::kCholmodSupernodalLlt;
    for (auto& f : factorizations_) {
      f = SparseFactorization(backend);
      f.analyze(A);
    }
  }
  void do_factorize(int k, const SparseMatrix& A) override { factorizations_[static_cast<std::size_t>(k)].factorize(A); }
  Eigen::MatrixXd do_solve(int k, const Eigen::Ref<const Eigen::MatrixXd>& B) const override {
    return factorizations_[static_cast<std::size_t>(k)].solve(B);
  }

 private:
  std::vector<SparseFactorization> factorizations_;
};

}  // namespace

SystemFactorizations::SystemFactorizations(int systems, FactorizationScheme scheme) {
  if (systems < 1) throw std::invalid_argument("SystemFactorizations: at least one system");
  if (scheme == FactorizationScheme::kSharedAnalysis) {
    impl_ = std::make_unique<SharedAnalysisBackend>(systems);
  } else {
    impl_ = std::make_unique<PerSystemBackend>(systems);
  }
}
SystemFactorizations::~SystemFactorizations() = default;
SystemFactorizations::SystemFactorizations(SystemFactorizations&&) noexcept = default;
SystemFactorizations& SystemFactorizations::operator=(SystemFactorizations&&) noexcept = default;

void SystemFactorizations::analyze(const SparseMatrix& A) { impl_->analyze(A); }
bool SystemFactorizations::analyzed_for(const SparseMatrix& A) const { return impl_->analyzed_for(A); }
void SystemFactorizations::factorize(int system, const SparseMatrix& A) { impl_->factorize(system, A); }
Eigen::MatrixXd SystemFactorizations::solve(int system, const Eigen::Ref<const Eigen::MatrixXd>& B) const {
  return impl_->solve(system, B);
}
int SystemFactorizations::systems() const { return impl_->systems(); }
FactorizationScheme SystemFactorizations::scheme() const { return impl_->scheme(); }
bool SystemFactorizations::factorized(int system) const { return impl_->factorized(system); }
Eigen::Index SystemFactorizations::size() const { return impl_->size(); }

}  // namespace depict::solver
