// The CIE 1931 2-degree standard colorimetric observer: the colour-matching functions x-bar,
// y-bar, z-bar at every 1 nm from 360 to 830 nm, as a table (data only; what integrates it:
// render/emission_table.cpp on the device path, reference/blackbody.cpp in the reference, each
// with its own quadrature; docs/media.md "Emission colours").
//
// Provenance: the values are the CIE's (CIE 015:2004 Colorimetry, 3rd ed., table T.4; the same
// as ISO/CIE 11664-1), copied digit for digit from the arrays CIE_X, CIE_Y and CIE_Z of pbrt-v4
// (github.com/mmp/pbrt-v4, src/pbrt/util/spectrum.cpp, commit 5f7a606806a4; pbrt-v4 is under the
// Apache License 2.0, the tabulated standard data are the CIE's). Checks on the copy
// (tests/test_blackbody.cpp): y-bar peaks at exactly 1 at 555 nm, x-bar(600) = 1.0622,
// z-bar(445) = 1.7826, and the 5 nm rows agree with CIE 015:2004's 5 nm table, e.g.
// x-bar(380) = 0.001368.
#pragma once

namespace vr::cie1931 {

inline constexpr int kFirstNm = 360;  // row 0
inline constexpr int kLastNm = 830;   // the last row
inline constexpr int kSamples = kLastNm - kFirstNm + 1;  // one row per nanometre: 471

// Row i: {x-bar, y-bar, z-bar} at wavelength kFirstNm + i nanometres.
extern const double kObserver[kSamples][3];

}  // namespace vr::cie1931
