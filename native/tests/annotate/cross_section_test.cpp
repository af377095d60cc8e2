#include "depict/annotate/cross_section.h"

#include <gtest/gtest.h>

namespace depict::annotate {
namespace {

TEST(AnnotateCrossSection, PaletteShapesAreNormalised) {
  for (CrossSectionShape s : {CrossSectionShape::kCircle, CrossSectionShape::kEllipse, CrossSectionShape::kSquare,
                              CrossSectionShape::kTriangle, CrossSectionShape::kHalfDisk}) {
    const CrossSection c = palette_cross_section(s, 40);
    EXPECT_NO_THROW(validate_cross_section(c));
    EXPECT_NEAR(c.points.rowwise().norm().maxCoeff(), 1.0, 1e-12);
  }
}

TEST(AnnotateCrossSection, NormaliseCentresScalesAndOrients) {
  Points2 sq(5, 2);  // clockwise, offset, closing point repeated
  sq << 10, 10, 10, 12, 12, 12, 12, 10, 10, 10;
  const CrossSection c = normalize_cross_section(sq);
  ASSERT_EQ(c.points.rows(), 4);
  EXPECT_NO_THROW(validate_cross_section(c));
  EXPECT_NEAR(c.points.colwise().mean().norm(), 0.0, 1e-12);
}

TEST(AnnotateCrossSection, RadiiOfCircleAndEllipse) {
  const Eigen::VectorXd rc = cross_section_radii(palette_cross_section(CrossSectionShape::kCircle, 256), 8);
  EXPECT_NEAR(rc.minCoeff(), 1.0, 1e-3);
  const Eigen::VectorXd re = cross_section_radii(palette_cross_section(CrossSectionShape::kEllipse, 256), 4);
  EXPECT_NEAR(re(0), 1.0, 1e-9);   // along the director
  EXPECT_NEAR(re(1), 0.5, 1e-3);   // along d_perp
}

TEST(AnnotateCrossSection, RejectsNonStarShapedAndDegenerate) {
  // A thin crescent: rays from its centroid cross it twice.
  Points2 crescent(40, 2);
  for (int k = 0; k < 20; ++k) {
    const double a = M_PI * k / 19;
    crescent.row(k) << std::cos(a), std::sin(a);
    crescent.row(39 - k) << 0.9 * std::cos(a), 0.9 * std::sin(a);
  }
  try {
    normalize_cross_section(crescent);
    FAIL();
  } catch (const AnnotateError& e) {
    EXPECT_EQ(e.kind(), AnnotateError::Kind::kNotStarShaped);
  }
  Points2 line(3, 2);
  line << 0, 0, 1, 1, 2, 2;
  EXPECT_THROW(normalize_cross_section(line), AnnotateError);
}

}  // namespace
}  // namespace depict::annotate
