  ! ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) ----

  ! x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order.
  pure real(dp) function e_powi(x, n)
    real(dp), intent(in) :: x
    integer, intent(in) :: n
    real(dp) :: square, product
    integer(8) :: e
    logical :: have
    e = abs(int(n, 8))
    square = x
    product = 1.0_dp
    have = .false.
    do while (e /= 0)
      if (iand(e, 1_8) == 1) then
        if (have) then
          product = product * square
        else
          product = square
          have = .true.
        end if
      end if
      e = shiftr(e, 1)
      if (e /= 0) square = square * square
    end do
    if (n < 0) then
      e_powi = 1.0_dp / product
    else
      e_powi = product
    end if
  end function e_powi

  ! Fortran SIGN(a, b) as the tape defines it: |a| when b >= 0 (also b = -0), else -|a|.
  pure real(dp) function e_sign(a, b)
    real(dp), intent(in) :: a, b
    e_sign = merge(abs(a), -abs(a), b >= 0.0_dp)
  end function e_sign

  ! IEEE 754-2019 minimum and maximum: NaN if either is NaN; -0 < +0.
  pure real(dp) function e_min(a, b)
    real(dp), intent(in) :: a, b
    if (ieee_is_nan(a) .or. ieee_is_nan(b)) then
      e_min = ieee_value(1.0_dp, ieee_quiet_nan)
    else if (a == b) then
      e_min = merge(a, b, sign(1.0_dp, a) < 0.0_dp)
    else
      e_min = merge(a, b, a < b)
    end if
  end function e_min

  pure real(dp) function e_max(a, b)
    real(dp), intent(in) :: a, b
    if (ieee_is_nan(a) .or. ieee_is_nan(b)) then
      e_max = ieee_value(1.0_dp, ieee_quiet_nan)
    else if (a == b) then
      e_max = merge(b, a, sign(1.0_dp, a) < 0.0_dp)
    else
      e_max = merge(a, b, a > b)
    end if
  end function e_max
