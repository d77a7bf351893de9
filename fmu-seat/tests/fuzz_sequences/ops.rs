//! The calls a fuzzed master makes, as data, and the proptest strategies that generate them.
//! Values are given as specs (`Nominal(1.3)`, `AboveMax(0.01)`, ...) and resolved against
//! the model description and the shadow when the call is made, so the sequences follow the
//! XML and shrink to readable ones.

use proptest::prelude::*;
use proptest::sample::select;

/// Which variable: an index into the variables of one causality (taken modulo their
/// number), or a value reference the FMU does not have.
#[derive(Clone, Debug)]
pub enum VarPick {
    Param(u8),
    Input(u8),
    Output(u8),
    Any(u8),
    Unknown(u32),
    /// By name (in the hand-written sequences).
    Named(&'static str),
}

/// A value, resolved against the variable it is for.
#[derive(Clone, Debug)]
pub enum Val {
    /// The start value times this factor (for a start of 0: factor - 1).
    Nominal(f64),
    /// One of the hostile constants.
    Const(f64),
    /// Any f64 bit pattern class.
    Any(f64),
    Min,
    Max,
    /// Below min by this relative amount (on a variable without min: -1).
    BelowMin(f64),
    /// Above max by this relative amount (on a variable without max: 1e100).
    AboveMax(f64),
    /// This fraction of the way from min to max (without both: Nominal(0.5 + 1.5 f)).
    InRange(f64),
}

/// The currentCommunicationPoint of a step.
#[derive(Clone, Debug)]
pub enum TimeSpec {
    /// The FMU's current time.
    Exact,
    /// Off by one part in 1e13: within any reasonable tolerance.
    Near,
    /// Off by `d · (1 + |t|)`: clearly not the current time.
    Off(f64),
    Abs(f64),
}

/// A communication step size.
#[derive(Clone, Debug)]
pub enum StepSpec {
    Val(f64),
    /// Exactly to stopTime.
    ToStop,
    /// Past stopTime by this relative amount.
    PastStop(f64),
}

/// An FMU state handle the master passes.
#[derive(Clone, Debug)]
pub enum HandlePick {
    /// One the instance handed out and that is still live (index modulo their number).
    Live(u8),
    /// One freed before (a dangling pointer).
    Freed(u8),
    /// A pointer into the master's own memory.
    Foreign,
    /// A state of another instance.
    Other,
    Null,
}

/// Where fmi2GetFMUstate / fmi2DeSerializeFMUstate put a state.
#[derive(Clone, Debug)]
pub enum Target {
    New,
    Into(HandlePick),
    /// The `fmi2FMUstate*` argument itself NULL.
    NullOut,
}

#[derive(Clone, Debug)]
pub enum BufSize {
    Exact,
    Smaller(u16),
    Larger(u16),
    Null,
}

/// A field of the serialized state, at its place in the `SEATFMU1` layout (magic, GUID,
/// phase u32, time, stop flag u8, stop time, then f64s: parameters, states, inputs, input
/// derivatives). In another layout the same bytes are just damage.
#[derive(Clone, Debug)]
pub enum Field {
    Phase(u32),
    Time(f64),
    StopFlag(u8),
    StopTime(f64),
    Param(u8, f64),
    State(u8, f64),
    Input(u8, f64),
}

#[derive(Clone, Debug)]
pub enum Damage {
    None,
    Flip {
        pos: u16,
        mask: u8,
    },
    Truncate(u16),
    Extend(Vec<u8>),
    Field(Field),
    /// The head of this buffer and the tail of another.
    Splice {
        other: u8,
        at: u16,
    },
    Empty,
    NullPointer,
}

#[derive(Clone, Copy, Debug)]
pub enum StatusFn {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Clone, Copy, Debug)]
pub enum OtherType {
    GetInteger,
    GetBoolean,
    GetString,
    SetInteger,
    SetBoolean,
    SetString,
}

#[derive(Clone, Debug)]
pub enum Cat {
    Known(u8),
    Unknown(&'static str),
}

#[derive(Clone, Debug)]
pub enum Op {
    Setup {
        tolerance: Option<f64>,
        start: f64,
        /// stopTimeDefined and stopTime = start + d (or this value itself when `abs`).
        stop: Option<(f64, bool)>,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    SetReal(Vec<(VarPick, Val)>),
    GetReal(Vec<VarPick>),
    SetInputDerivatives(Vec<(VarPick, i32, Val)>),
    GetOutputDerivatives(Vec<(VarPick, i32)>),
    DirectionalDerivative {
        unknowns: Vec<VarPick>,
        knowns: Vec<(VarPick, Val)>,
    },
    DoStep {
        t: TimeSpec,
        h: StepSpec,
        no_set_prior: bool,
    },
    GetState(Target),
    SetState(HandlePick),
    FreeState(HandlePick),
    StateSize(HandlePick),
    Serialize(HandlePick, BufSize),
    Deserialize {
        source: u8,
        damage: Damage,
        into: Target,
    },
    Status(StatusFn, u32),
    CancelStep,
    DebugLogging(bool, Vec<Cat>),
    OtherType(OtherType, Vec<VarPick>),
}

// ---- strategies --------------------------------------------------------------------------

pub fn hostile() -> impl Strategy<Value = f64> {
    select(vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e308,
        -1e308,
        f64::MAX,
        f64::MIN,
        1e100,
        -1e100,
        1e73,
        1e-300,
        5e-324,
        -5e-324,
        f64::MIN_POSITIVE,
        0.0,
        -0.0,
        -1.0,
        -15.0,
        1.0,
        1e6,
        -1e6,
    ])
}

fn val() -> impl Strategy<Value = Val> {
    prop_oneof![
        4 => (0.5f64..2.0).prop_map(Val::Nominal),
        3 => hostile().prop_map(Val::Const),
        1 => any::<f64>().prop_map(Val::Any),
        1 => Just(Val::Min),
        1 => Just(Val::Max),
        1 => select(vec![1e-9, 1e-3, 0.5, 10.0]).prop_map(Val::BelowMin),
        1 => select(vec![1e-9, 1e-3, 0.5, 10.0]).prop_map(Val::AboveMax),
        2 => (0.0f64..=1.0).prop_map(Val::InRange),
    ]
}

/// A variable, mostly parameters, inputs or outputs as the weights say.
fn pick((p, i, o): (u32, u32, u32)) -> impl Strategy<Value = VarPick> {
    prop_oneof![
        p => any::<u8>().prop_map(VarPick::Param),
        i => any::<u8>().prop_map(VarPick::Input),
        o => any::<u8>().prop_map(VarPick::Output),
        1 => any::<u8>().prop_map(VarPick::Any),
        1 => select(vec![999u32, 54, 60, 100, u32::MAX, 1 << 31]).prop_map(VarPick::Unknown),
    ]
}

fn var(settable: bool) -> impl Strategy<Value = VarPick> {
    pick(if settable { (6, 3, 1) } else { (2, 2, 4) })
}

fn handle() -> impl Strategy<Value = HandlePick> {
    prop_oneof![
        8 => any::<u8>().prop_map(HandlePick::Live),
        1 => any::<u8>().prop_map(HandlePick::Freed),
        1 => Just(HandlePick::Foreign),
        1 => Just(HandlePick::Other),
        1 => Just(HandlePick::Null),
    ]
}

fn target() -> impl Strategy<Value = Target> {
    prop_oneof![
        6 => Just(Target::New),
        3 => handle().prop_map(Target::Into),
        1 => Just(Target::NullOut),
    ]
}

fn field() -> impl Strategy<Value = Field> {
    prop_oneof![
        select(vec![
            0u32,
            3,
            1 << 3,
            1 << 4,
            1 << 6,
            1 << 7,
            1 << 8,
            u32::MAX
        ])
        .prop_map(Field::Phase),
        hostile().prop_map(Field::Time),
        select(vec![2u8, 255]).prop_map(Field::StopFlag),
        hostile().prop_map(Field::StopTime),
        (any::<u8>(), hostile()).prop_map(|(k, v)| Field::Param(k, v)),
        (any::<u8>(), hostile()).prop_map(|(k, v)| Field::State(k, v)),
        (any::<u8>(), hostile()).prop_map(|(k, v)| Field::Input(k, v)),
    ]
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        4 => Just(Damage::None),
        3 => (any::<u16>(), 1u8..=255).prop_map(|(pos, mask)| Damage::Flip { pos, mask }),
        1 => any::<u16>().prop_map(Damage::Truncate),
        1 => prop::collection::vec(any::<u8>(), 1..16).prop_map(Damage::Extend),
        4 => field().prop_map(Damage::Field),
        1 => (any::<u8>(), any::<u16>()).prop_map(|(other, at)| Damage::Splice { other, at }),
        1 => Just(Damage::Empty),
        1 => Just(Damage::NullPointer),
    ]
}

fn step() -> impl Strategy<Value = Op> {
    let t = prop_oneof![
        12 => Just(TimeSpec::Exact),
        1 => Just(TimeSpec::Near),
        1 => select(vec![1e-6, 1e-3, 1.0, -1e-6, -1.0]).prop_map(TimeSpec::Off),
        1 => select(vec![0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300]).prop_map(TimeSpec::Abs),
    ];
    let h = prop_oneof![
        10 => (-5.0f64..-2.0).prop_map(|e| StepSpec::Val(10f64.powf(e))),
        2 => select(vec![5e-324, 1e-300, 1e-12, 0.05, 0.1, 0.5, 2.0, 100.0, 1e6, 1e300, f64::MAX])
            .prop_map(StepSpec::Val),
        2 => select(vec![0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]).prop_map(StepSpec::Val),
        1 => Just(StepSpec::ToStop),
        1 => select(vec![1e-9, 1e-3, 1.0]).prop_map(StepSpec::PastStop),
    ];
    (t, h, any::<bool>()).prop_map(|(t, h, no_set_prior)| Op::DoStep { t, h, no_set_prior })
}

fn setup() -> impl Strategy<Value = Op> {
    let start = prop_oneof![
        6 => select(vec![0.0, 1.5, -2.25, 100.0]),
        1 => select(vec![1e300, -1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]),
        1 => any::<f64>(),
    ];
    let stop = prop_oneof![
        3 => Just(None),
        4 => select(vec![0.0, 1e-3, 0.05, 5.0, 1e6]).prop_map(|d| Some((d, false))),
        1 => select(vec![-1.0, -1e-9]).prop_map(|d| Some((d, false))),
        1 => select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY]).prop_map(|x| Some((x, true))),
    ];
    let tolerance = prop_oneof![
        3 => Just(None),
        1 => select(vec![1e-6, 1e-4, 0.0, -1.0, f64::NAN, f64::INFINITY]).prop_map(Some),
    ];
    (tolerance, start, stop).prop_map(|(tolerance, start, stop)| Op::Setup {
        tolerance,
        start,
        stop,
    })
}

pub fn op() -> impl Strategy<Value = Op> {
    let n = || 0usize..4;
    prop_oneof![
        2 => setup(),
        2 => Just(Op::EnterInit),
        2 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        8 => prop::collection::vec((var(true), val()), 1..3).prop_map(Op::SetReal),
        3 => prop::collection::vec(var(false), n()).prop_map(Op::GetReal),
        2 => prop::collection::vec((pick((1, 8, 1)), select(vec![1, 1, 1, 0, 2, 3, -1]), val()), 1..3)
            .prop_map(Op::SetInputDerivatives),
        2 => prop::collection::vec((pick((1, 1, 8)), select(vec![1, 1, 2, 2, 0, 3, -1])), 1..4)
            .prop_map(Op::GetOutputDerivatives),
        1 => (prop::collection::vec(var(false), n()), prop::collection::vec((var(true), val()), n()))
            .prop_map(|(unknowns, knowns)| Op::DirectionalDerivative { unknowns, knowns }),
        10 => step(),
        3 => target().prop_map(Op::GetState),
        2 => handle().prop_map(Op::SetState),
        1 => handle().prop_map(Op::FreeState),
        1 => handle().prop_map(Op::StateSize),
        2 => (handle(), prop_oneof![
                6 => Just(BufSize::Exact),
                1 => (1u16..64).prop_map(BufSize::Smaller),
                1 => (1u16..64).prop_map(BufSize::Larger),
                1 => Just(BufSize::Null),
            ]).prop_map(|(h, b)| Op::Serialize(h, b)),
        4 => (any::<u8>(), damage(), target())
            .prop_map(|(source, damage, into)| Op::Deserialize { source, damage, into }),
        1 => (
                select(vec![StatusFn::Status, StatusFn::Real, StatusFn::Integer, StatusFn::Boolean, StatusFn::String]),
                select(vec![0u32, 1, 2, 3, 4, u32::MAX]),
            ).prop_map(|(f, k)| Op::Status(f, k)),
        1 => Just(Op::CancelStep),
        1 => (any::<bool>(), prop::collection::vec(prop_oneof![
                4 => any::<u8>().prop_map(Cat::Known),
                1 => select(vec!["logEverything", "", "LOGCALLS", "logAll"]).prop_map(Cat::Unknown),
            ], 0..3)).prop_map(|(on, c)| Op::DebugLogging(on, c)),
        1 => (
                select(vec![OtherType::GetInteger, OtherType::GetBoolean, OtherType::GetString,
                            OtherType::SetInteger, OtherType::SetBoolean, OtherType::SetString]),
                prop::collection::vec(var(false), n()),
            ).prop_map(|(f, v)| Op::OtherType(f, v)),
    ]
}

/// One fuzzed run: the standard start of a simulation up to some point (0: none; 1:
/// fmi2SetupExperiment; 2: and fmi2EnterInitializationMode; 3: and
/// fmi2ExitInitializationMode), then the calls.
#[derive(Clone, Debug)]
pub struct Case {
    pub logging: bool,
    pub prelude: u8,
    pub stop: Option<f64>,
    pub ops: Vec<Op>,
}

pub fn case(max_ops: usize) -> impl Strategy<Value = Case> {
    (
        prop::bool::weighted(0.1),
        prop_oneof![3 => 0u8..=2, 7 => Just(3u8)],
        prop_oneof![2 => Just(None), 1 => select(vec![0.01, 0.1, 1.0, 5.0]).prop_map(Some)],
        prop::collection::vec(op(), 1..=max_ops),
    )
        .prop_map(|(logging, prelude, stop, ops)| Case {
            logging,
            prelude,
            stop,
            ops,
        })
}
