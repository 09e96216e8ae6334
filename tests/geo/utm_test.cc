#include "geo/utm.h"

#include <gtest/gtest.h>

#include "geo/ecef.h"

namespace pgloc {
namespace {

TEST(UtmTest, CentralMeridianOnEquator) {
  const UtmProjector p({31, true});
  const Eigen::Vector2d e = p.Forward(0.0, 3.0);
  EXPECT_NEAR(e.x(), 500000.0, 1e-6);
  EXPECT_NEAR(e.y(), 0.0, 1e-6);
}

TEST(UtmTest, PublishedCnTowerPosition) {
  // Wikipedia "Universal Transverse Mercator coordinate system": the CN
  // Tower, 43°38'33.24"N 79°23'13.7"W, is at 17T 630084 m E 4833438 m N.
  const UtmZone z = StandardZone(43.642567, -79.387139);
  EXPECT_EQ(z.zone, 17);
  const Eigen::Vector2d e = UtmProjector(z).Forward(43.642567, -79.387139);
  EXPECT_NEAR(e.x(), 630084.0, 1.0);
  EXPECT_NEAR(e.y(), 4833438.0, 1.0);
}

TEST(UtmTest, SouthernHemisphereUsesFalseNorthing) {
  const UtmProjector p({59, false});
  const Eigen::Vector2d e = p.Forward(-1e-7, 171.0);
  EXPECT_NEAR(e.x(), 500000.0, 1e-3);
  EXPECT_NEAR(e.y(), 10000000.0, 0.1);
}

TEST(UtmTest, RoundTripsAtSeveralPoints) {
  struct P { double lat, lon; };
  for (const P& q : {P{51.44, 5.47}, P{35.1653, 136.8815}, P{52.5096, 13.3760},
                     P{-45.8788, 170.5028}, P{-33.8688, -70.6}, P{64.1, -21.9}}) {
    const UtmProjector p(StandardZone(q.lat, q.lon));
    double lat, lon;
    p.Reverse(p.Forward(q.lat, q.lon), &lat, &lon);
    EXPECT_NEAR(lat, q.lat, 1e-9);
    EXPECT_NEAR(lon, q.lon, 1e-9);
  }
}

TEST(UtmTest, ForcedZoneAcrossBoundaryIsContinuous) {
  // 6 deg E is the 31/32 boundary: a drive crossing it stays in zone 31.
  const UtmProjector p({31, true});
  const Eigen::Vector2d a = p.Forward(51.0, 5.9999);
  const Eigen::Vector2d b = p.Forward(51.0, 6.0001);
  EXPECT_NEAR((b - a).norm(), 14.0, 0.2);  // 0.0002 deg of longitude at 51 N
}

TEST(UtmTest, ParsesZones) {
  auto z = ParseUtmZone("\"53S\"");
  ASSERT_TRUE(z.ok());
  EXPECT_EQ(z->zone, 53);
  EXPECT_TRUE(z->north);  // band S is north of the equator
  auto s = ParseUtmZone("59G");
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->north);
  EXPECT_EQ(s->EpsgCode(), 32759);
  EXPECT_FALSE(ParseUtmZone("61U").ok());
  EXPECT_FALSE(ParseUtmZone("abc").ok());
}

TEST(EcefTest, RoundTrip) {
  const Eigen::Vector3d e = GeodeticToEcef(52.5, 13.4, 40.0);
  double lat, lon, alt;
  EcefToGeodetic(e, &lat, &lon, &alt);
  EXPECT_NEAR(lat, 52.5, 1e-10);
  EXPECT_NEAR(lon, 13.4, 1e-10);
  EXPECT_NEAR(alt, 40.0, 1e-6);
  // Equator, prime meridian: x = semi-major axis.
  EXPECT_NEAR(GeodeticToEcef(0, 0, 0).x(), 6378137.0, 1e-6);
}

}  // namespace
}  // namespace pgloc
