//! Reading a card file by a layout: data sets of cards, each card's values by its format
//! (with Fortran's format reversion: a list longer than the format continues on the next
//! line), turned into parameter overrides, case lists and the run's settings.

use crate::format::{read_field, Edit, Value};
use crate::layout::{Action, CardSpec, Count, FieldSpec, Layout, Role, MAX_FIELD_VALUES};
use crate::CardError;

/// One value as read: which field element, where, and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldValue {
    /// The card number.
    pub card: u32,
    /// The element's name (`BETAE`, `KG(3)`, `RYZA(1,2)`).
    pub name: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based first and last column.
    pub columns: (usize, usize),
    /// The value.
    pub value: Value,
}

/// A case list: one case per value of a model parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseList {
    /// The model parameter (`OMEGAC`).
    pub param: String,
    /// Its values, one per case, in card order.
    pub values: Vec<f64>,
    /// The card it came from.
    pub card: u32,
}

/// One data set: cards 1 to the last, read once.
#[derive(Clone, Debug, PartialEq)]
pub struct DataSet {
    /// 1-based number in the file.
    pub number: usize,
    /// 1-based line of its first card.
    pub first_line: usize,
    /// The title (trailing blanks removed; empty when blank).
    pub title: String,
    /// Parameter overrides, in card order: `("KG[3]", 40.0)`.
    pub params: Vec<(String, f64)>,
    /// The case lists, in card order.
    pub case_lists: Vec<CaseList>,
    /// Start time, if a field has that role.
    pub start: Option<f64>,
    /// Stop time.
    pub stop: Option<f64>,
    /// Print interval.
    pub print: Option<f64>,
    /// Plot interval.
    pub plot: Option<f64>,
    /// Groups to print, in the order listed.
    pub print_groups: Vec<u32>,
    /// Groups to plot, in the order listed (groups that cannot be plotted are left out, with
    /// a warning).
    pub plot_groups: Vec<u32>,
    /// Things worth telling the user that do not stop the run.
    pub warnings: Vec<String>,
    /// Every value read, in order.
    pub values: Vec<FieldValue>,
}

impl DataSet {
    /// The cases: the product of the case lists, the first list varying slowest (nested
    /// loops, the first list outermost). Each case is its `(param, value)` pairs.
    pub fn cases(&self) -> Vec<Vec<(String, f64)>> {
        let mut out: Vec<Vec<(String, f64)>> = vec![Vec::new()];
        for list in &self.case_lists {
            out = out
                .into_iter()
                .flat_map(|c| {
                    list.values.iter().map(move |&v| {
                        let mut c = c.clone();
                        c.push((list.param.clone(), v));
                        c
                    })
                })
                .collect();
        }
        if self.case_lists.is_empty() {
            Vec::new()
        } else {
            out
        }
    }

    /// The value read for a field element (`IXF`, `KG(3)`).
    pub fn value(&self, name: &str) -> Option<&FieldValue> {
        self.values.iter().find(|v| v.name == name)
    }
}

/// Lines of the card file, as characters (columns are characters).
struct Lines<'a> {
    lines: Vec<&'a str>,
    next: usize,
}

/// Read every data set of `text` by `layout`. A data set starts at card 1 and ends after
/// the last card; lines left over that are not all blank start another data set (blank
/// lines before it are skipped, so a title card of a data set must not be blank).
pub fn read_cards(layout: &Layout, text: &str) -> Result<Vec<DataSet>, Box<CardError>> {
    let mut lines = Lines {
        lines: text.lines().collect(),
        next: 0,
    };
    let mut sets = Vec::new();
    loop {
        let rest_blank = lines.lines[lines.next..]
            .iter()
            .all(|l| l.trim().is_empty());
        if rest_blank {
            if sets.is_empty() {
                let card = &layout.cards[0];
                return Err(Box::new(CardError {
                    card: card.number,
                    fields: card.field_list(),
                    field: None,
                    line: 1,
                    columns: None,
                    why: "the card file is empty".into(),
                    help: None,
                    data_set: 1,
                }));
            }
            return Ok(sets);
        }
        // Blank lines between data sets are skipped (so a data set's title must not be blank).
        while lines.lines[lines.next].trim().is_empty() {
            lines.next += 1;
        }
        let set = read_set(layout, &mut lines, sets.len() + 1)?;
        sets.push(set);
    }
}

fn read_set(
    layout: &Layout,
    lines: &mut Lines<'_>,
    number: usize,
) -> Result<DataSet, Box<CardError>> {
    let mut set = DataSet {
        number,
        first_line: lines.next + 1,
        title: String::new(),
        params: Vec::new(),
        case_lists: Vec::new(),
        start: None,
        stop: None,
        print: None,
        plot: None,
        print_groups: Vec::new(),
        plot_groups: Vec::new(),
        warnings: Vec::new(),
        values: Vec::new(),
    };
    for card in &layout.cards {
        if let Some(c) = &card.condition {
            let x = set
                .value(&c.field)
                .and_then(|v| v.value.number())
                .unwrap_or(f64::NAN);
            if !c.holds(x) {
                continue;
            }
        }
        read_card(layout, card, lines, &mut set)?;
    }
    finish(layout, &mut set)?;
    Ok(set)
}

fn card_error(card: &CardSpec, set: usize, line: usize, why: String) -> Box<CardError> {
    Box::new(CardError {
        card: card.number,
        fields: card.field_list(),
        field: None,
        line,
        columns: None,
        why,
        help: None,
        data_set: set,
    })
}

fn field_error(
    card: &CardSpec,
    set: usize,
    v: &FieldValue,
    why: String,
    help: Option<String>,
) -> Box<CardError> {
    Box::new(CardError {
        card: card.number,
        fields: card.field_list(),
        field: Some(v.name.clone()),
        line: v.line,
        columns: Some(v.columns),
        why,
        help,
        data_set: set,
    })
}

fn read_card(
    layout: &Layout,
    card: &CardSpec,
    lines: &mut Lines<'_>,
    set: &mut DataSet,
) -> Result<(), Box<CardError>> {
    let _ = layout;
    // The READ list: (field, element index, element name).
    let mut items: Vec<(&FieldSpec, String)> = Vec::new();
    for f in &card.fields {
        let n = match &f.count {
            Count::Dims(d) => d.iter().product::<usize>(),
            Count::Field(name) => {
                let v = set
                    .value(name)
                    .and_then(|v| v.value.number())
                    .unwrap_or(0.0);
                if v > MAX_FIELD_VALUES as f64 {
                    let why = format!(
                        "{name} = {v} asks for more values of `{}` than the limit of {MAX_FIELD_VALUES} for one field",
                        f.name
                    );
                    let mut e = card_error(card, set.number, lines.next + 1, why);
                    if let Some(fv) = set.value(name) {
                        e.line = fv.line;
                        e.columns = Some(fv.columns);
                        e.field = Some(name.clone());
                    }
                    return Err(e);
                }
                v.max(0.0) as usize
            }
        };
        if n == 0 {
            if let (Action::Cases(p), Count::Field(count)) = (&f.action, &f.count) {
                let why = format!(
                    "{count} = 0 leaves no values of `{}` for the cases of {p}",
                    f.name
                );
                let mut e = card_error(card, set.number, lines.next + 1, why);
                if let Some(v) = set.value(count) {
                    e.line = v.line;
                    e.columns = Some(v.columns);
                    e.field = Some(count.clone());
                }
                e.help = Some(format!(
                    "give {count} as the number of values on card {}",
                    card.number
                ));
                return Err(e);
            }
        }
        items.extend((0..n).map(|k| (f, f.element_name(k))));
    }
    let edits = &card.format.edits;
    let record_width = card.format.record_width();
    let mut first = true;
    let mut values: Vec<(usize, FieldValue)> = Vec::new(); // (item index, value)
    let mut item = 0;
    // Each pass reads one record (line) under the whole format; the list continues on a new
    // record when the format is used up (format reversion).
    while first || item < items.len() {
        first = false;
        let Some(&text) = lines.lines.get(lines.next) else {
            let what = match items.get(item) {
                Some((_, name)) if item > 0 => {
                    format!("the file ends before `{name}` (the card continues on another line)")
                }
                _ => "the file ends before this card".to_string(),
            };
            return Err(card_error(card, set.number, lines.next + 1, what));
        };
        let line = lines.next + 1;
        lines.next += 1;
        let chars: Vec<char> = text.chars().collect();
        if let Some(p) = chars.iter().position(|&c| c == '\t') {
            let mut e = card_error(
                card,
                set.number,
                line,
                "a tab character: cards have fixed columns".into(),
            );
            e.columns = Some((p + 1, p + 1));
            e.help = Some("replace the tab with spaces so every value stays in its columns".into());
            return Err(e);
        }
        let mut col = 0usize;
        for edit in edits {
            if item == items.len() {
                break;
            }
            let w = edit.width();
            if let Edit::Skip { .. } = edit {
                col += w;
                continue;
            }
            let field_text: String = chars.iter().skip(col).take(w).collect();
            let (f, name) = &items[item];
            let fv = FieldValue {
                card: card.number,
                name: name.clone(),
                line,
                columns: (col + 1, col + w),
                value: Value::Real(0.0),
            };
            let value = read_field(&field_text, edit)
                .map_err(|p| field_error(card, set.number, &fv, p.why, p.help))?;
            let fv = FieldValue { value, ..fv };
            if let (Some((lo, hi)), Some(x)) = (f.range, fv.value.number()) {
                if !(lo..=hi).contains(&x) {
                    return Err(field_error(
                        card,
                        set.number,
                        &fv,
                        format!("{} is outside {lo}..{hi}", show(x)),
                        None,
                    ));
                }
            }
            values.push((item, fv));
            col += w;
            item += 1;
        }
        // Text the format does not read would be ignored by Fortran; here it is an error, so
        // a value in the wrong columns is never dropped silently.
        let used = if item == items.len() {
            col
        } else {
            record_width
        };
        if let Some(p) = chars.iter().skip(used).position(|c| !c.is_whitespace()) {
            let start = used + p;
            let end = chars.len() - chars.iter().rev().take_while(|c| c.is_whitespace()).count();
            let extra: String = chars[start..end].iter().collect();
            let mut e = card_error(
                card,
                set.number,
                line,
                format!(
                    "`{extra}` is beyond the last field the format ({}) reads",
                    card.format.text
                ),
            );
            e.columns = Some((start + 1, end));
            e.help = Some(format!(
                "the card's {} value(s) take columns 1-{used} of this line; check the count and the columns",
                values.iter().filter(|(_, v)| v.line == line).count()
            ));
            return Err(e);
        }
    }
    for (i, fv) in values {
        let (f, _) = &items[i];
        let k = items[..i]
            .iter()
            .filter(|(g, _)| std::ptr::eq(*g, *f))
            .count();
        apply(card, f, k, &fv, set)?;
        set.values.push(fv);
    }
    Ok(())
}

/// Numbers in messages: whole numbers without a point.
fn show(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 {
        format!("{}", x as i64)
    } else {
        format!("{x}")
    }
}

fn apply(
    card: &CardSpec,
    f: &FieldSpec,
    k: usize,
    fv: &FieldValue,
    set: &mut DataSet,
) -> Result<(), Box<CardError>> {
    match &f.action {
        Action::None => {}
        Action::Params(targets) => {
            if let (Some(Some(name)), Some(x)) = (targets.get(k), fv.value.number()) {
                set.params.push((name.clone(), x));
            }
        }
        Action::Cases(param) => {
            let x = fv.value.number().unwrap_or(f64::NAN);
            match set.case_lists.iter_mut().find(|l| &l.param == param) {
                Some(l) => l.values.push(x),
                None => set.case_lists.push(CaseList {
                    param: param.clone(),
                    values: vec![x],
                    card: card.number,
                }),
            }
        }
        Action::Roles(roles) => {
            let role = if roles == &[Role::Title] {
                Role::Title
            } else {
                roles[k]
            };
            let x = fv.value.number();
            match role {
                Role::Title => {
                    // Blanks between A fields are kept; the end is trimmed in `finish`.
                    if let Value::Text(t) = &fv.value {
                        set.title.push_str(t);
                    }
                }
                Role::Start => set.start = x,
                Role::Stop => set.stop = x,
                Role::Print => set.print = x,
                Role::Plot => set.plot = x,
                Role::PrintGroups | Role::PlotGroups => {
                    // Groups are checked once the layout's groups are known (in `finish`).
                    let v = x.unwrap_or(0.0) as i64;
                    let list = groups_of(v);
                    if role == Role::PrintGroups {
                        set.print_groups = list;
                    } else {
                        set.plot_groups = list;
                    }
                }
            }
        }
    }
    Ok(())
}

/// The digits of `I1I2I3I4 0`, zeros dropped (validity is checked in `finish`).
fn groups_of(v: i64) -> Vec<u32> {
    v.abs()
        .to_string()
        .chars()
        .filter_map(|c| c.to_digit(10))
        .filter(|&d| d != 0)
        .collect()
}

/// The card and the value read for the field with `role`.
fn located<'a>(
    layout: &'a Layout,
    set: &DataSet,
    role: Role,
) -> Option<(&'a CardSpec, FieldValue)> {
    let (c, f, k) = layout.cards.iter().find_map(|c| {
        c.fields.iter().find_map(|f| match &f.action {
            Action::Roles(r) => r.iter().position(|&x| x == role).map(|k| (c, f, k)),
            _ => None,
        })
    })?;
    let name = f.element_name(k);
    set.value(&name).map(|v| (c, v.clone()))
}

/// Checks of the whole data set: group digits, times and intervals.
fn finish(layout: &Layout, set: &mut DataSet) -> Result<(), Box<CardError>> {
    set.title = set.title.trim().to_string();
    // Every combination of the case lists is a case: their product is held to the limit of
    // one field too, before `DataSet::cases` lists them.
    let mut count = 1usize;
    for list in &set.case_lists {
        count = count.saturating_mul(list.values.len());
        if count > MAX_FIELD_VALUES {
            let card = layout.cards.iter().find(|c| c.number == list.card);
            let names: Vec<&str> = set.case_lists.iter().map(|l| l.param.as_str()).collect();
            let why = format!(
                "the case lists of {} make more than {MAX_FIELD_VALUES} cases, the limit of one data set",
                names.join(", ")
            );
            return Err(match card {
                Some(card) => card_error(card, set.number, set.first_line, why),
                None => Box::new(CardError {
                    card: list.card,
                    fields: list.param.clone(),
                    field: None,
                    line: set.first_line,
                    columns: None,
                    why,
                    help: None,
                    data_set: set.number,
                }),
            });
        }
    }
    let located = |set: &DataSet, role: Role| located(layout, set, role);
    for role in [Role::PrintGroups, Role::PlotGroups] {
        let Some((card, fv)) = located(set, role) else {
            continue;
        };
        let v = fv.value.number().unwrap_or(0.0) as i64;
        if v < 0 {
            return Err(field_error(
                card,
                set.number,
                &fv,
                format!("{v} is negative"),
                Some("write the group digits, as in 12340".into()),
            ));
        }
        let list = groups_of(v);
        let known: Vec<u32> = layout.groups.iter().map(|g| g.number).collect();
        for (i, d) in list.iter().enumerate() {
            if !known.contains(d) {
                let names = known
                    .iter()
                    .map(|g| g.to_string())
                    .collect::<Vec<_>>()
                    .join(", ");
                return Err(field_error(
                    card,
                    set.number,
                    &fv,
                    format!("{v} lists group {d}, which does not exist"),
                    Some(format!(
                        "the groups are {names}; write their digits then a 0, as in 12340"
                    )),
                ));
            }
            if list[..i].contains(d) {
                return Err(field_error(
                    card,
                    set.number,
                    &fv,
                    format!("{v} lists group {d} twice"),
                    None,
                ));
            }
        }
        if role == Role::PlotGroups {
            let mut kept = Vec::new();
            for d in list {
                let g = layout
                    .groups
                    .iter()
                    .find(|g| g.number == d)
                    .expect("checked above");
                if g.frames.is_empty() {
                    set.warnings.push(format!(
                        "{} lists group {d} ({}), which is printed but not plotted",
                        fv.name, g.title
                    ));
                } else {
                    kept.push(d);
                }
            }
            set.plot_groups = kept;
        }
    }
    if let (Some(t0), Some(t1)) = (set.start, set.stop) {
        if t1 <= t0 {
            if let Some((card, fv)) = located(set, Role::Stop) {
                return Err(field_error(
                    card,
                    set.number,
                    &fv,
                    format!(
                        "the stop time {} is not after the start time {}",
                        show(t1),
                        show(t0)
                    ),
                    None,
                ));
            }
        }
    }
    for (role, groups) in [
        (Role::Print, !set.print_groups.is_empty()),
        (Role::Plot, !set.plot_groups.is_empty()),
    ] {
        let v = if role == Role::Print {
            set.print
        } else {
            set.plot
        };
        if let (Some(x), true) = (v, groups) {
            if x <= 0.0 {
                if let Some((card, fv)) = located(set, role) {
                    return Err(field_error(
                        card,
                        set.number,
                        &fv,
                        format!("the interval must be positive, but it is {}", show(x)),
                        None,
                    ));
                }
            }
        }
    }
    for list in &set.case_lists {
        if let Some(x) = list.values.iter().find(|x| !x.is_finite()) {
            let card = layout
                .cards
                .iter()
                .find(|c| c.number == list.card)
                .expect("a case list has a card");
            return Err(card_error(
                card,
                set.number,
                set.first_line,
                format!("case value {x} is not a number"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_layout;

    const LAYOUT: &str = r#"
card 1 (13A6,A2)
    TITLE(14) is title
card 2 (4I4)
    IM in 0..1 -> IM
    NFREQ in 1..18
    IXF in 0..2 -> IXF
    NFFREQ in 0..18
card 3 (6E12.6)
    OMEGAC(NFREQ) cases of OMEGAC
card 4 (3E12.6)
    PS, BETAE, KC
card 5 (6E12.6) if IXF == 2
    OMEGAF(NFFREQ) cases of OMEGAF
card 6 (6E12.6)
    KG(6) -> KG[1..6]
    KF(3) -> KF[1] - KF[3]
card 7 (4E12.6,2I5)
    TSTART is start
    TEND is stop
    OUTFRQ(2) is print, plot
    IPROPT is print-groups
    IPLOPT is plot-groups
group 1 "ONE"
    frame "a"
        A = x
group 4 "ALL" states
"#;

    fn layout() -> Layout {
        // Card 4 of LAYOUT has a list on one line, which the layout does not allow: build it
        // from field lines instead.
        let text = LAYOUT.replace(
            "    PS, BETAE, KC\n",
            "    PS -> PS\n    BETAE -> BETAE\n    KC -> KC\n",
        );
        parse_layout(&text).unwrap()
    }

    const GOOD: [&str; 10] = [
        "A SMALL SAMPLE",
        "   1   8   2   2",
        "      3.1000      4.7124      6.2832      9.4248     12.5664     15.7080",
        "     18.8496     25.1327",
        "      3000.0     1.0E+05      0.002",
        "        10.0        20.0",
        "        40.0        40.0        40.0        40.0        40.0        40.0",
        "         7.5         0.0         7.5",
        "         0.0         2.0        0.01       0.002",
        "",
    ];

    fn good() -> Vec<String> {
        let mut v: Vec<String> = GOOD.iter().map(|s| s.to_string()).collect();
        v[8] = format!("{}{:>5}{:>5}", GOOD[8], 14, 10);
        v
    }

    #[test]
    fn a_data_set_with_continuation_lines_and_a_product_of_cases() {
        let text = good().join("\n");
        let sets = read_cards(&layout(), &text).unwrap();
        assert_eq!(sets.len(), 1);
        let s = &sets[0];
        assert_eq!(s.title, "A SMALL SAMPLE");
        assert_eq!(s.case_lists[0].values.len(), 8);
        assert_eq!(s.case_lists[0].values[7], 25.1327);
        assert_eq!(s.case_lists[1].values, vec![10.0, 20.0]);
        let cases = s.cases();
        assert_eq!(cases.len(), 16);
        assert_eq!(
            cases[1],
            vec![("OMEGAC".to_string(), 3.1), ("OMEGAF".to_string(), 20.0)]
        );
        assert_eq!(cases[15][0].1, 25.1327);
        assert!(s.params.contains(&("BETAE".to_string(), 1.0e5)));
        assert!(s.params.contains(&("KG[6]".to_string(), 40.0)));
        assert!(s.params.contains(&("KF[3]".to_string(), 7.5)));
        assert!(!s.params.iter().any(|(n, _)| n == "KF[2]"));
        assert_eq!(
            (s.start, s.stop, s.print, s.plot),
            (Some(0.0), Some(2.0), Some(0.01), Some(0.002))
        );
        assert_eq!(s.print_groups, vec![1, 4]);
        assert_eq!(s.plot_groups, vec![1]);
        let v = s.value("OMEGAC(7)").unwrap();
        assert_eq!((v.line, v.columns), (4, (1, 12)));
        let kc = s.value("KC").unwrap();
        assert_eq!((kc.line, kc.columns), (5, (25, 36)));
    }

    #[test]
    fn cards_skipped_by_a_condition_and_repeated_data_sets() {
        let mut one = good();
        one[1] = "   0   8   0   0".into();
        one.remove(5); // no OMEGAF card when IXF = 0
        let text = [one.clone(), one].concat().join("\n");
        let sets = read_cards(&layout(), &text).unwrap();
        assert_eq!(sets.len(), 2);
        assert_eq!(sets[1].number, 2);
        assert_eq!(sets[1].first_line, 10);
        assert_eq!(sets[1].cases().len(), 8);
    }

    fn error(edit: impl Fn(&mut Vec<String>)) -> String {
        let mut v = good();
        edit(&mut v);
        read_cards(&layout(), &v.join("\n"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn errors_name_card_field_line_and_columns() {
        assert_eq!(
            error(|v| v[4] = "      3000.0     1.0e5x      0.002".into()),
            "card 4 (PS, BETAE, KC), field BETAE, columns 13-24 of line 5: `1.0e5x` is not a number"
        );
        assert_eq!(
            error(|v| v[1] = "   1  19   2   2".into()),
            "card 2 (IM, NFREQ, IXF, NFFREQ), field NFREQ, columns 5-8 of line 2: 19 is outside 1..18"
        );
        assert_eq!(
            error(|v| v[6] = "        40.0        40.0        40.0        40.0        40.0        40.0        40.0".into()),
            "card 6 (KG, KF), columns 81-84 of line 7: `40.0` is beyond the last field the format (6E12.6) reads"
        );
        assert_eq!(
            error(|v| v.truncate(7)),
            "card 6 (KG, KF), line 8: the file ends before `KF(1)` (the card continues on another line)"
        );
        assert_eq!(
            error(|v| v[8] = format!("{}{:>5}{:>5}", GOOD[8], 15, 0)),
            "card 7 (TSTART, TEND, OUTFRQ, IPROPT, IPLOPT), field IPROPT, columns 49-53 of line 9: 15 lists group 5, which does not exist"
        );
        assert_eq!(
            error(|v| v[8] = format!("         1.0         1.0        0.01       0.002{:>5}{:>5}", 10, 0)),
            "card 7 (TSTART, TEND, OUTFRQ, IPROPT, IPLOPT), field TEND, columns 13-24 of line 9: the stop time 1 is not after the start time 1"
        );
        assert_eq!(
            error(|v| v[4] = "\t3000.0".into()),
            "card 4 (PS, BETAE, KC), column 1 of line 5: a tab character: cards have fixed columns"
        );
        assert_eq!(
            read_cards(&layout(), "\n \n").unwrap_err().why,
            "the card file is empty"
        );
    }

    #[test]
    fn a_count_beyond_the_limit_is_refused_before_reading() {
        let layout =
            parse_layout("card 1 (I10)\n    N\ncard 2 (E12.6)\n    W(N) cases of W\n").unwrap();
        let e = read_cards(&layout, " 100000000\n         1.0\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "card 2 (W), field N, columns 1-10 of line 1: N = 100000000 asks for more values of `W` than the limit of 100000 for one field"
        );
        let sets = read_cards(&layout, "         2\n         1.0\n         2.0\n").unwrap();
        assert_eq!(sets[0].case_lists[0].values, vec![1.0, 2.0]);
        // Two lists of 1000 values make a million cases.
        let two = parse_layout(
            "card 1 (2I10)\n    N\n    M\ncard 2 (E12.6)\n    W(N) cases of W\ncard 3 (E12.6)\n    U(M) cases of U\n",
        )
        .unwrap();
        let text = format!("      1000      1000\n{}", "         1.0\n".repeat(2000));
        assert_eq!(
            read_cards(&two, &text).unwrap_err().to_string(),
            "card 3 (U), line 1: the case lists of W, U make more than 100000 cases, the limit of one data set"
        );
    }

    #[test]
    fn a_group_that_cannot_be_plotted_is_a_warning() {
        let mut v = good();
        v[8] = format!("{}{:>5}{:>5}", GOOD[8], 10, 140);
        let sets = read_cards(&layout(), &v.join("\n")).unwrap();
        assert_eq!(sets[0].plot_groups, vec![1]);
        assert_eq!(
            sets[0].warnings,
            vec!["IPLOPT lists group 4 (ALL), which is printed but not plotted".to_string()]
        );
    }
}
