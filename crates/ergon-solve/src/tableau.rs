//! Butcher tableaux of every explicit method, as data for the single RK engine.

/// How a tableau estimates the local error of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ErrorEstimate {
    /// No estimate: the method can only run with fixed steps.
    None,
    /// An embedded solution b̂; the error is h·Σ (b_j − b̂_j) k_j.
    Embedded(&'static [f64]),
    /// Error weights e; the error is h·Σ e_j k_j (Merson's and England's formulas).
    Weights(&'static [f64]),
    /// Hairer's DOP853 pair of estimators: a 5th-order one (weights `e5`) and a 3rd-order
    /// embedded solution `b3`, combined as in Hairer's code.
    Dop853 {
        /// Weights of the 5th-order error estimate.
        e5: &'static [f64],
        /// The 3rd-order embedded solution.
        b3: &'static [f64],
    },
}

/// An explicit Runge–Kutta method: nodes `c`, the strictly lower triangle `a` (row i holds
/// a_i0..a_i,i-1), weights `b`, an error estimate and an FSAL flag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
    /// Short name for messages.
    pub name: &'static str,
    /// Nodes c_i.
    pub c: &'static [f64],
    /// Row i has exactly i coefficients.
    pub a: &'static [&'static [f64]],
    /// Weights of the propagated solution.
    pub b: &'static [f64],
    /// Local error estimate.
    pub error: ErrorEstimate,
    /// Order of the propagated solution.
    pub order: u32,
    /// Order q of the error estimate as used by the modern controller (exponent 1/(q+1)).
    pub error_order: u32,
    /// First same as last: the last stage is f(t + h, y_new) and seeds the next step.
    pub fsal: bool,
    /// A continuous extension of the method's own order less one, as the weights d_j of
    /// Shampine's form used in Hairer's DOPRI5 (see `RkEngine::dense`); needs `fsal`.
    pub dense: Option<&'static [f64]>,
}

impl Tableau {
    /// Number of stages.
    pub fn stages(&self) -> usize {
        self.b.len()
    }
}

/// Forward Euler.
pub const EULER: Tableau = Tableau {
    name: "Euler",
    c: &[0.0],
    a: &[&[]],
    b: &[1.0],
    error: ErrorEstimate::None,
    order: 1,
    error_order: 0,
    fsal: false,
    dense: None,
};

/// The classical fourth-order Runge–Kutta method.
pub const RK4: Tableau = Tableau {
    name: "RK4",
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    error: ErrorEstimate::None,
    order: 4,
    error_order: 0,
    fsal: false,
    dense: None,
};

/// Dormand–Prince 5(4), FSAL.
pub const DOPRI5: Tableau = Tableau {
    name: "Dormand-Prince 5(4)",
    c: &[0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0],
    a: &[
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: &[
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    error: ErrorEstimate::Weights(&[
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ]),
    order: 5,
    error_order: 4,
    fsal: true,
    // Hairer & Wanner's DOPRI5 (contd5): a 4th-order interpolant from the step's stages.
    dense: Some(&[
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]),
};

/// Merson 4(3) with R = |2k1 − 9k3 + 8k4 − k5| / 30 (LEANS.md §1).
pub const MERSON: Tableau = Tableau {
    name: "Merson 4(3)",
    c: &[0.0, 1.0 / 3.0, 1.0 / 3.0, 0.5, 1.0],
    a: &[
        &[],
        &[1.0 / 3.0],
        &[1.0 / 6.0, 1.0 / 6.0],
        &[0.125, 0.0, 0.375],
        &[0.5, 0.0, -1.5, 2.0],
    ],
    b: &[1.0 / 6.0, 0.0, 0.0, 2.0 / 3.0, 1.0 / 6.0],
    error: ErrorEstimate::Weights(&[2.0 / 30.0, 0.0, -9.0 / 30.0, 8.0 / 30.0, -1.0 / 30.0]),
    order: 4,
    error_order: 3,
    fsal: false,
    dense: None,
};

/// England's one-step 6-stage 4(5) form (LEANS.md §2a); the 4th-order solution is propagated.
pub const ENGLAND_ONE_STEP: Tableau = Tableau {
    name: "England 4(5)",
    c: &[0.0, 0.5, 0.5, 1.0, 2.0 / 3.0, 0.2],
    a: &[
        &[],
        &[0.5],
        &[0.25, 0.25],
        &[0.0, -1.0, 2.0],
        &[7.0 / 27.0, 10.0 / 27.0, 0.0, 1.0 / 27.0],
        &[
            28.0 / 625.0,
            -125.0 / 625.0,
            546.0 / 625.0,
            54.0 / 625.0,
            -378.0 / 625.0,
        ],
    ],
    b: &[1.0 / 6.0, 0.0, 4.0 / 6.0, 1.0 / 6.0, 0.0, 0.0],
    error: ErrorEstimate::Weights(&[
        -42.0 / 336.0,
        0.0,
        -224.0 / 336.0,
        -21.0 / 336.0,
        162.0 / 336.0,
        125.0 / 336.0,
    ]),
    order: 4,
    error_order: 4,
    fsal: false,
    dense: None,
};

/// England's two-step form (LEANS.md §2b) written as one 9-stage tableau over the double
/// step h: stages 1–4 are the first h/2 step, 5–7 and 9 the second, and stage 8 is the extra
/// evaluation r that feeds err = (−a1 + 4a3 + 17a4 − 23a5 + 4a7 − r)/90 (with a_i = (h/2) f_i).
pub const ENGLAND_TWO_STEP: Tableau = Tableau {
    name: "England two-step 4(5)",
    c: &[0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0],
    a: &[
        &[],
        &[0.25],
        &[0.125, 0.125],
        &[0.0, -0.5, 1.0],
        &[1.0 / 12.0, 0.0, 1.0 / 3.0, 1.0 / 12.0],
        &[1.0 / 12.0, 0.0, 1.0 / 3.0, 1.0 / 12.0, 0.25],
        &[1.0 / 12.0, 0.0, 1.0 / 3.0, 1.0 / 12.0, 0.125, 0.125],
        &[
            -1.0 / 12.0,
            -8.0,
            23.0 / 3.0,
            -121.0 / 12.0,
            12.0,
            0.5,
            -1.0,
        ],
        &[1.0 / 12.0, 0.0, 1.0 / 3.0, 1.0 / 12.0, 0.0, -0.5, 1.0, 0.0],
    ],
    b: &[
        1.0 / 12.0,
        0.0,
        1.0 / 3.0,
        1.0 / 12.0,
        1.0 / 12.0,
        0.0,
        1.0 / 3.0,
        0.0,
        1.0 / 12.0,
    ],
    error: ErrorEstimate::Weights(&[
        -1.0 / 180.0,
        0.0,
        4.0 / 180.0,
        17.0 / 180.0,
        -23.0 / 180.0,
        0.0,
        4.0 / 180.0,
        -1.0 / 180.0,
        0.0,
    ]),
    order: 4,
    error_order: 4,
    fsal: false,
    dense: None,
};
