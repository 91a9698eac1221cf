! Calls the UMAT exactly as an Abaqus-style Fortran host does: an external
! SUBROUTINE UMAT with the full argument list, CMNAME a CHARACTER*80 (gfortran
! appends its hidden length), everything by reference. The C++ test calls
! this routine through ISO_C_BINDING and compares with the C++ API.
subroutine fortran_call_umat(cmname_c, ntens, nstatv, nprops, stress, statev, ddsdde, &
                             stran, dstran, props, pnewdt) bind(C, name="fortran_call_umat")
  use iso_c_binding, only: c_char, c_int, c_double
  implicit none
  character(kind=c_char), intent(in) :: cmname_c(80)
  integer(c_int), value :: ntens, nstatv, nprops
  real(c_double), intent(inout) :: stress(ntens), statev(nstatv), ddsdde(ntens, ntens), pnewdt
  real(c_double), intent(in) :: stran(ntens), dstran(ntens), props(nprops)
  external umat

  character(len=80) :: cmname
  double precision :: sse, spd, scd, rpl, drpldt, dtime, temp, dtemp, celent
  double precision :: ddsddt(6), drplde(6), time(2), predef(1), dpred(1), coords(3)
  double precision :: drot(3, 3), dfgrd0(3, 3), dfgrd1(3, 3)
  integer :: ndi, nshr, ntens_f, nstatv_f, nprops_f, noel, npt, layer, kspt, kstep, kinc, i

  do i = 1, 80
    cmname(i:i) = cmname_c(i)
  end do
  sse = 0; spd = 0; scd = 0; rpl = 0; drpldt = 0; dtime = 1; temp = 0; dtemp = 0; celent = 1
  ddsddt = 0; drplde = 0; time = 0; predef = 0; dpred = 0; coords = 0
  drot = 0; dfgrd0 = 0; dfgrd1 = 0
  do i = 1, 3
    drot(i, i) = 1; dfgrd0(i, i) = 1; dfgrd1(i, i) = 1
  end do
  ndi = 3
  nshr = ntens - 3
  ntens_f = ntens; nstatv_f = nstatv; nprops_f = nprops
  noel = 1; npt = 1; layer = 1; kspt = 1; kstep = 1; kinc = 1
  call umat(stress, statev, ddsdde, sse, spd, scd, rpl, ddsddt, drplde, drpldt, &
            stran, dstran, time, dtime, temp, dtemp, predef, dpred, cmname, &
            ndi, nshr, ntens_f, nstatv_f, props, nprops_f, coords, drot, pnewdt, &
            celent, dfgrd0, dfgrd1, noel, npt, layer, kspt, kstep, kinc)
end subroutine fortran_call_umat
