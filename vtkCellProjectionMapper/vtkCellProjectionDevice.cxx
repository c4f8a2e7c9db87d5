// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionDevice.h"

#include <cstdlib>
#include <initializer_list>

namespace vtkCellProjection
{

int LocalRank()
{
  for (const char* name : {"OMPI_COMM_WORLD_LOCAL_RANK", "MPI_LOCALRANKID",
         "MV2_COMM_WORLD_LOCAL_RANK", "SLURM_LOCALID", "PALS_LOCAL_RANKID"})
    if (const char* v = std::getenv(name))
      return std::atoi(v);
  return 0;
}

int SelectDevice(int requested, int localRank, int deviceCount)
{
  if (deviceCount <= 0)
    return -1;
  if (requested >= 0)
    return requested < deviceCount ? requested : deviceCount - 1;
  return (localRank < 0 ? 0 : localRank) % deviceCount;
}

} // namespace vtkCellProjection
