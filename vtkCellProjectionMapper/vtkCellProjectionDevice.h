// SPDX-License-Identifier: BSD-3-Clause
// Which GPU a process renders on: in an MPI run each rank takes its own
// (local rank modulo the visible devices), so ranks on one node do not share
// a device by accident; a user's choice overrides.
#ifndef vtkCellProjectionDevice_h
#define vtkCellProjectionDevice_h

namespace vtkCellProjection
{
// The process's rank on its node from the launcher's environment (Open MPI,
// MPICH/Hydra, MVAPICH, Slurm); 0 when not launched by one.
int LocalRank();

// requested >= 0 wins (clamped to the devices there are); else
// localRank modulo deviceCount. -1 when there is no device.
int SelectDevice(int requested, int localRank, int deviceCount);
}

#endif
