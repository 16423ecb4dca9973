// Platform note P2 regression: SUNDIALS' CVODE and Simbody's own integrators (including the
// CPodes integrator that carries Simbody's bundled SUNDIALS symbols) work in one binary.
// Nothing at link time warns when the symbols clash; this test does.

#include <Simbody.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <gtest/gtest.h>

#include <cmath>

namespace {

int decay(sunrealtype, N_Vector y, N_Vector ydot, void*) {
  NV_Ith_S(ydot, 0) = -2.0 * NV_Ith_S(y, 0);
  return 0;
}

TEST(PlatformP2, CvodeBdfWithDenseSolverWorks) {
  SUNContext ctx;
  ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
  N_Vector y = N_VNew_Serial(1, ctx);
  NV_Ith_S(y, 0) = 1.0;
  void* mem = CVodeCreate(CV_BDF, ctx);
  ASSERT_NE(mem, nullptr);
  ASSERT_EQ(CVodeInit(mem, decay, 0.0, y), CV_SUCCESS);
  ASSERT_EQ(CVodeSStolerances(mem, 1e-10, 1e-12), CV_SUCCESS);
  SUNMatrix A = SUNDenseMatrix(1, 1, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  ASSERT_NE(LS, nullptr) << "SUNLinSol_Dense returned NULL: SUNDIALS symbols bound to Simbody's copy";
  ASSERT_EQ(CVodeSetLinearSolver(mem, LS, A), CV_SUCCESS);
  sunrealtype t = 0;
  ASSERT_EQ(CVode(mem, 1.0, y, &t, CV_NORMAL), CV_SUCCESS);
  EXPECT_NEAR(NV_Ith_S(y, 0), std::exp(-2.0), 1e-8);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  CVodeFree(&mem);
  SUNContext_Free(&ctx);
}

TEST(PlatformP2, SimbodyCpodesIntegratorWorks) {
  // A pendulum: period-independent check that the energy is conserved by CPodes.
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::Force::UniformGravity gravity(forces, matter, SimTK::Vec3(0, -9.81, 0));
  SimTK::Body::Rigid body(SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::Inertia(0.01)));
  SimTK::MobilizedBody::Pin pendulum(matter.updGround(), SimTK::Transform(), body,
                                     SimTK::Transform(SimTK::Vec3(0, 1, 0)));
  system.realizeTopology();
  SimTK::State s = system.getDefaultState();
  pendulum.setAngle(s, 0.5);
  system.realize(s, SimTK::Stage::Dynamics);
  const double e0 = system.calcEnergy(s);
  SimTK::CPodesIntegrator integ(system);
  integ.setAccuracy(1e-9);
  SimTK::TimeStepper ts(system, integ);
  ts.initialize(s);
  ts.stepTo(1.0);
  system.realize(integ.getState(), SimTK::Stage::Dynamics);
  EXPECT_NEAR(system.calcEnergy(integ.getState()), e0, 1e-6);
  EXPECT_NEAR(integ.getState().getTime(), 1.0, 1e-12);
}

}  // namespace
