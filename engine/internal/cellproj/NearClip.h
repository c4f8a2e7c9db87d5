// SPDX-License-Identifier: BSD-3-Clause
// Tetrahedra that cross the near plane (a camera inside the mesh) cannot be
// projected as they are: clip them to depth >= near and split what is left
// into at most three tetrahedra, all in front of the eye.
#pragma once

#include "Geometry.h"

namespace cellproj
{

// Point where edge a-b meets the near plane. The endpoints are taken in a
// canonical order so the two tetrahedra sharing the edge get the same point.
CP_INLINE void nearEdgePoint(
  const Frame& f, const double ea[3], float sa, const double eb[3], float sb, ProjectedVertex& out)
{
  const bool swap =
    (eb[0] < ea[0]) || (eb[0] == ea[0] && (eb[1] < ea[1] || (eb[1] == ea[1] && eb[2] < ea[2])));
  const double* p = swap ? eb : ea;
  const double* q = swap ? ea : eb;
  const double sp = swap ? sb : sa, sq = swap ? sa : sb;
  const double dp = -p[2], dq = -q[2];
  const double t = (f.nearDepth - dp) / (dq - dp);
  double e[3];
  for (int i = 0; i < 3; ++i)
    e[i] = p[i] + t * (q[i] - p[i]);
  projectEye(f, e, sp + t * (sq - sp), out);
  // Exactly on the near plane, whatever the rounding above.
  out.z = static_cast<float>(wOfDepth(f.dm, f.nearDepth));
}

// Returns the number of tetrahedra written to out (0 to 3).
CP_INLINE int clipTetrahedronNear(
  const Frame& f, const double eye[4][3], const float s[4], ProjectedVertex out[3][4])
{
  int kept[4], cut[4], nk = 0, nc = 0;
  for (int i = 0; i < 4; ++i)
  {
    if (-eye[i][2] > f.nearDepth)
      kept[nk++] = i;
    else
      cut[nc++] = i;
  }
  if (nk == 0)
    return 0;
  ProjectedVertex P[4];
  for (int i = 0; i < nk; ++i)
    projectEye(f, eye[kept[i]], s[kept[i]], P[kept[i]]);
  if (nk == 4)
  {
    for (int i = 0; i < 4; ++i)
      out[0][i] = P[i];
    return 1;
  }
  ProjectedVertex I[4][4]; // I[k][c]: on edge kept k - cut c
  for (int a = 0; a < nk; ++a)
    for (int c = 0; c < nc; ++c)
      nearEdgePoint(f, eye[kept[a]], s[kept[a]], eye[cut[c]], s[cut[c]], I[a][c]);
  if (nk == 1)
  {
    out[0][0] = P[kept[0]];
    out[0][1] = I[0][0];
    out[0][2] = I[0][1];
    out[0][3] = I[0][2];
    return 1;
  }
  // A prism with ends (A, B, C) and (A', B', C'), split into three.
  ProjectedVertex A, B, C, A2, B2, C2;
  if (nk == 3)
  {
    A = P[kept[0]], B = P[kept[1]], C = P[kept[2]];
    A2 = I[0][0], B2 = I[1][0], C2 = I[2][0];
  }
  else
  {
    A = P[kept[0]], B = I[0][0], C = I[0][1];
    A2 = P[kept[1]], B2 = I[1][0], C2 = I[1][1];
  }
  const ProjectedVertex t[3][4] = {{A, B, C, A2}, {B, C, A2, B2}, {C, A2, B2, C2}};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 4; ++i)
      out[k][i] = t[k][i];
  return 3;
}

} // namespace cellproj
