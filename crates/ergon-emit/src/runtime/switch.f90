  ! ---- Switch location (Illinois regula falsi on the guards) -------------------------------

  subroutine hermite(t, out)
    real(dp), intent(in) :: t
    real(dp), intent(out) :: out(ny)
    real(dp) :: s, h00, h10, h01, h11
    integer :: i
    s = (t - herm_t0) / herm_h
    h00 = (1.0_dp + 2.0_dp * s) * (1.0_dp - s) * (1.0_dp - s)
    h10 = s * (1.0_dp - s) * (1.0_dp - s)
    h01 = s * s * (3.0_dp - 2.0_dp * s)
    h11 = s * s * (s - 1.0_dp)
    do i = 1, ny
      out(i) = ((h00 * herm_y0(i) + (h10 * herm_h) * herm_f0(i)) + h01 * herm_y1(i)) + (h11 * herm_h) * herm_f1(i)
    end do
  end subroutine hermite

  ! Guards at t, on the Hermite interpolant (phase 1) or on a true RK step from
  ! (t_cur, y_cur) (phase 2).
  subroutine located_guards(phase, t, g)
    integer, intent(in) :: phase
    real(dp), intent(in) :: t
    real(dp), intent(out) :: g(nga)
    real(dp) :: yb(ny)
    if (phase == 1) then
      call hermite(t, yb)
      call guards(t, yb, g)
    else
      call rk_step(t_cur, y_cur, t - t_cur)
      call guards(t, y_new, g)
    end if
  end subroutine located_guards

  integer function crossing_guard(ga, gb)
    real(dp), intent(in) :: ga(nga), gb(nga)
    integer :: i
    crossing_guard = 0
    do i = 1, ng
      if (ga(i) >= 0.0_dp .and. gb(i) < 0.0_dp) then
        crossing_guard = i
        return
      end if
    end do
  end function crossing_guard

  ! Narrows [ta, tb] until it is at most tol wide; returns the crossing guard or 0.
  integer function locate(phase, ta, tb, ga, gb, tol, hints, n_hints)
    integer, intent(in) :: phase, n_hints
    real(dp), intent(inout) :: ta, tb, ga(nga), gb(nga)
    real(dp), intent(in) :: tol, hints(2)
    real(dp) :: width, tau, margin, g(nga)
    integer :: side, hint, iter, i
    logical :: right
    locate = crossing_guard(ga, gb)
    if (locate == 0) return
    side = 0   ! 0 none, 1 left, 2 right
    hint = 0
    do iter = 0, 399
      width = tb - ta
      if (width <= tol) exit
      if (hint < n_hints) then
        hint = hint + 1
        tau = hints(hint)
      else if (mod(iter, 6) == 5) then
        tau = 0.5_dp * (ta + tb)
      else
        tau = tb   ! the earliest secant root among the crossing guards
        do i = 1, ng
          if (ga(i) >= 0.0_dp .and. gb(i) < 0.0_dp) tau = fmin2(tau, ta + width * ga(i) / (ga(i) - gb(i)))
        end do
      end if
      margin = 1e-3_dp * fmin2(tol, width)
      if (ieee_is_finite(tau)) then
        if (tau < ta + margin) tau = ta + margin
        if (tau > tb - margin) tau = tb - margin
      else
        tau = 0.5_dp * (ta + tb)
      end if
      call located_guards(phase, tau, g)
      right = .false.
      do i = 1, ng
        if (ga(i) >= 0.0_dp .and. g(i) < 0.0_dp) right = .true.
      end do
      if (right) then
        tb = tau
        gb = g
        if (side == 2) ga = ga * 0.5_dp
        side = 2
      else
        ta = tau
        ga = g
        if (side == 1) gb = gb * 0.5_dp
        side = 1
      end if
    end do
    locate = crossing_guard(ga, gb)
  end function locate

  ! After an accepted step to t_end: if a guard went negative, move to the right end of the
  ! located bracket and re-derive the modes. True when a switch was made.
  logical function check_switch(t_end)
    real(dp), intent(in) :: t_end
    real(dp) :: ga(nga), gb(nga), t0_, h, tol, ta, tb, hints(2)
    integer :: n_hints
    check_switch = .false.
    call guards(t_end, y_new, g_new)
    if (crossing_guard(g_cur, g_new) == 0) return
    t0_ = t_cur
    h = t_end - t_cur
    tol = fmax2(1e-12_dp * fmax2(abs(t0_), 1.0_dp), 1e-9_dp * h)
    herm_t0 = t0_; herm_h = h
    herm_y0 = y_cur; herm_f0 = kst(:, 1); herm_y1 = y_new
    if (fsal) then
      herm_f1 = kst(:, nst)
    else
      call eval_rhs(t_end, y_new, herm_f1)
    end if
    ga = g_cur; gb = g_new; ta = t0_; tb = t_end
    hints = 0.0_dp
    n_hints = 0
    if (locate(1, ta, tb, ga, gb, tol, hints, 0) > 0) then
      hints = [tb, ta]
      n_hints = 2
    end if
    ga = g_cur; gb = g_new; ta = t0_; tb = t_end
    if (locate(2, ta, tb, ga, gb, tol, hints, n_hints) == 0) return
    call rk_step(t0_, y_cur, tb - t0_)
    t_cur = tb
    y_cur = y_new
    k1_valid = .false.
    call update_modes(t_cur, y_cur, modes)
    call guards(t_cur, y_cur, g_cur)
    if (t_cur - last_switch < 1e-9_dp * (t1 - t0)) then
      small_switches = small_switches + 1
      if (small_switches >= 100) call fail(t_cur, y_cur, &
          'a term switches back and forth without the solution moving on (sticking is not handled)')
    else
      small_switches = 0
    end if
    last_switch = t_cur
    check_switch = .true.
  end function check_switch

  ! One step attempt towards target: accepted (t advances, possibly only to a switch) or
  ! rejected (the proposal shrinks).
  subroutine attempt(target)
    real(dp), intent(in) :: target
    real(dp) :: remaining, h, t_end
    logical :: landing, clipped
    if (steps + rejected >= max_steps) call fail(t_cur, y_cur, 'too many steps')
    remaining = target - t_cur
    landing = remaining <= h_prop * (1.0_dp + 1e-6_dp)
    if (landing) then
      h = remaining
    else
      h = h_prop
    end if
    if (.not. landing .and. too_small(h)) call step_too_small(h)
    clipped = h < h_prop
    call ensure_k1()
    call rk_step(t_cur, y_cur, h)
    if (.not. accept_or_reject(h, clipped)) return
    steps = steps + 1
    if (landing) then
      t_end = target
    else
      t_end = t_cur + h
    end if
    if (ng > 0) then
      if (check_switch(t_end)) return
    end if
    t_cur = t_end
    y_cur = y_new
    g_cur = g_new
    if (fsal) then
      kst(:, 1) = kst(:, nst)
    else
      k1_valid = .false.
    end if
  end subroutine attempt

