//! The leg edit form's state: one text field per [`LegSpec::FIELDS`] entry, each checked by
//! [`LegSpec::set_field`] with its error shown in place; applying also plans the edited
//! scenario, so a leg that parses but cannot be solved (a position inside the body, too short a
//! tof for its revolutions) is reported before it replaces the old one. Applying it anyway
//! takes a second apply. Nothing changes in the scenario until the app applies the result.

use super::input::TextInput;
use super::keys::{self, Action, Context};
use crate::scenario::{LegSpec, Scenario};
use crossterm::event::KeyEvent;

/// One field of the form.
#[derive(Clone, Debug, PartialEq)]
pub struct FormField {
    pub name: &'static str,
    pub input: TextInput,
    /// The text the field started with (unchanged fields are not parsed again).
    pub original: String,
    pub error: Option<String>,
}

/// The form over one leg.
#[derive(Clone, Debug, PartialEq)]
pub struct EditForm {
    /// The app's id of the leg being edited.
    pub leg_id: u64,
    pub original: LegSpec,
    pub fields: Vec<FormField>,
    /// The selected row: a field, or `fields.len()` for [apply].
    pub sel: usize,
    /// Why the edited leg cannot be solved (set by an apply; a second apply keeps it anyway).
    pub plan_error: Option<String>,
}

/// What a key did to the form.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Continue,
    Discard,
    Apply(Box<LegSpec>),
}

impl EditForm {
    pub fn new(leg_id: u64, spec: &LegSpec) -> EditForm {
        let fields = LegSpec::FIELDS
            .iter()
            .map(|&name| {
                let text = spec.field_text(name).unwrap_or_default();
                FormField {
                    name,
                    input: TextInput::new(text.clone()),
                    original: text,
                    error: None,
                }
            })
            .collect();
        EditForm {
            leg_id,
            original: spec.clone(),
            fields,
            sel: 0,
            plan_error: None,
        }
    }

    /// The row index of [apply].
    pub fn apply_row(&self) -> usize {
        self.fields.len()
    }

    /// Whether any field differs from what it started with.
    pub fn changed(&self) -> bool {
        self.fields.iter().any(|f| f.input.text != f.original)
    }

    /// Pastes into the selected field.
    pub fn paste(&mut self, text: &str) {
        if let Some(f) = self.fields.get_mut(self.sel) {
            f.input.insert_str(text);
            self.plan_error = None;
        }
    }

    /// Checks field `k` alone against the original leg; true when it is fine.
    fn check(&mut self, k: usize) -> bool {
        let Some(f) = self.fields.get(k) else {
            return true;
        };
        let mut probe = self.original.clone();
        let error = probe
            .set_field(f.name, &f.input.text)
            .err()
            .map(|e| e.to_string());
        let ok = error.is_none();
        self.fields[k].error = error;
        ok
    }

    /// Checks field `k` in the scenario: whether the leg, with that field alone changed, can
    /// be planned as far as that field is concerned (a moon the body does not have, a tof too
    /// short for the revolutions). On a refusal the error goes under the field; true when fine.
    fn check_in_plan(&mut self, k: usize, scenario: &Scenario, index: usize) -> bool {
        let Some(f) = self.fields.get(k) else {
            return true;
        };
        let mut probe = self.original.clone();
        if probe.set_field(f.name, &f.input.text).is_err() || index >= scenario.legs.len() {
            return true; // the field check reports it, or there is nothing to plan against
        }
        let mut trial = scenario.clone();
        trial.legs[index] = probe;
        let issue = match trial.plan() {
            Ok(plan) => plan.legs.get(index).and_then(|l| l.as_ref().err()).cloned(),
            Err(issue) => Some(issue),
        };
        match issue {
            Some(issue) if issue.field.split(['.', '[']).next() == Some(f.name) => {
                self.fields[k].error = Some(issue.message.clone());
                false
            }
            _ => true,
        }
    }

    /// The edited leg, or None (with the errors in place) when a field is refused.
    pub fn build(&mut self) -> Option<LegSpec> {
        let mut spec = self.original.clone();
        let mut ok = true;
        for f in &mut self.fields {
            if f.input.text == f.original {
                f.error = None;
                continue;
            }
            f.error = spec
                .set_field(f.name, &f.input.text)
                .err()
                .map(|e| e.to_string());
            ok &= f.error.is_none();
        }
        ok.then_some(spec)
    }

    fn try_apply(&mut self, scenario: &Scenario, index: usize) -> Outcome {
        let Some(spec) = self.build() else {
            if let Some(k) = self.fields.iter().position(|f| f.error.is_some()) {
                self.sel = k;
            }
            return Outcome::Continue;
        };
        if self.plan_error.is_some() {
            return Outcome::Apply(Box::new(spec));
        }
        let mut trial = scenario.clone();
        if index < trial.legs.len() {
            trial.legs[index] = spec.clone();
        }
        let issue = match trial.plan() {
            Ok(plan) => plan.legs.get(index).and_then(|l| l.as_ref().err()).cloned(),
            Err(issue) => Some(issue),
        };
        match issue {
            None => Outcome::Apply(Box::new(spec)),
            Some(issue) => {
                let head = issue.field.split(['.', '[']).next().unwrap_or("");
                if let Some(k) = self.fields.iter().position(|f| f.name == head) {
                    self.fields[k].error = Some(issue.message.clone());
                    // The fix goes into the field at fault.
                    self.sel = k;
                }
                self.plan_error = Some(issue.to_string());
                Outcome::Continue
            }
        }
    }

    /// Handles a key; `scenario` and `index` (the leg's position) are for the plan check.
    /// Keys the table does not bind in the form edit the selected field.
    pub fn handle(&mut self, key: &KeyEvent, scenario: &Scenario, index: usize) -> Outcome {
        let n = self.fields.len();
        match keys::lookup(&[Context::Form], key) {
            Some(Action::Discard) => return Outcome::Discard,
            Some(Action::Apply) => return self.try_apply(scenario, index),
            Some(Action::PrevField) => {
                self.check(self.sel);
                self.sel = self.sel.checked_sub(1).unwrap_or(n);
            }
            Some(Action::NextField) => {
                self.check(self.sel);
                self.sel = (self.sel + 1) % (n + 1);
            }
            Some(Action::Check) => {
                if self.sel == n {
                    return self.try_apply(scenario, index);
                }
                // Stays on a field with an error, so the fix goes into it.
                if self.check(self.sel) && self.check_in_plan(self.sel, scenario, index) {
                    self.sel += 1;
                }
            }
            _ => {
                if let Some(f) = self.fields.get_mut(self.sel)
                    && f.input.handle(key)
                {
                    self.plan_error = None;
                }
            }
        }
        Outcome::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crossterm::event::{KeyCode, KeyModifiers};

    fn key(c: KeyCode) -> KeyEvent {
        KeyEvent::new(c, KeyModifiers::NONE)
    }

    fn scenario() -> Scenario {
        // The tour these edits were written against (its first leg an ordinary 0-revolution
        // leg), kept as a test fixture when the shipped tour became a flyby tour.
        Scenario::parse(include_str!("../../tests/data/jovian-legs.toml"), "jovian")
            .unwrap()
            .scenario
    }

    fn type_into(form: &mut EditForm, field: &str, text: &str, sc: &Scenario) {
        form.sel = form.fields.iter().position(|f| f.name == field).unwrap();
        form.handle(
            &KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL),
            sc,
            0,
        );
        form.handle(&key(KeyCode::End), sc, 0);
        for c in text.chars() {
            form.handle(&key(KeyCode::Char(c)), sc, 0);
        }
    }

    #[test]
    fn a_bad_field_shows_its_error_and_blocks_apply() {
        let sc = scenario();
        let mut form = EditForm::new(1, &sc.legs[0]);
        type_into(&mut form, "tof", "3 weeks", &sc);
        assert_eq!(form.handle(&key(KeyCode::Enter), &sc, 0), Outcome::Continue);
        let k = form.fields.iter().position(|f| f.name == "tof").unwrap();
        assert!(form.fields[k].error.is_some(), "{:?}", form.fields[k]);
        assert_eq!(form.sel, k, "stays on the bad field");
        form.sel = form.apply_row();
        assert_eq!(form.handle(&key(KeyCode::Enter), &sc, 0), Outcome::Continue);
        assert_eq!(form.sel, k);
    }

    #[test]
    fn a_good_edit_applies_and_an_unsolvable_one_needs_a_second_apply() {
        let sc = scenario();
        let mut form = EditForm::new(1, &sc.legs[0]);
        type_into(&mut form, "tof", "3.1 d", &sc);
        let out = form.handle(
            &KeyEvent::new(KeyCode::Char('s'), KeyModifiers::CONTROL),
            &sc,
            0,
        );
        let Outcome::Apply(spec) = out else {
            panic!("{out:?}")
        };
        assert_eq!(spec.tof.unwrap().seconds, 3.1 * 86400.0);

        let mut form = EditForm::new(1, &sc.legs[0]);
        type_into(&mut form, "revs", "9", &sc);
        let ctrl_s = KeyEvent::new(KeyCode::Char('s'), KeyModifiers::CONTROL);
        assert_eq!(form.handle(&ctrl_s, &sc, 0), Outcome::Continue);
        assert!(form.plan_error.as_deref().unwrap().contains("revs"));
        let k = form.fields.iter().position(|f| f.name == "revs").unwrap();
        assert!(form.fields[k].error.is_some());
        assert!(matches!(form.handle(&ctrl_s, &sc, 0), Outcome::Apply(_)));
    }

    #[test]
    fn enter_stays_on_a_field_the_plan_refuses_and_a_refused_apply_goes_to_it() {
        let sc = scenario();
        let mut form = EditForm::new(1, &sc.legs[0]);
        // Parses as a field, but Jupiter has no Titan.
        type_into(&mut form, "departure", "{ moon = \"Titan\" }", &sc);
        let k = form.sel;
        assert_eq!(form.handle(&key(KeyCode::Enter), &sc, 0), Outcome::Continue);
        assert_eq!(form.sel, k, "stays on the field with the error");
        assert!(form.fields[k].error.is_some());
        // From another row, a refused apply moves to the field at fault.
        form.sel = form.apply_row();
        let ctrl_s = KeyEvent::new(KeyCode::Char('s'), KeyModifiers::CONTROL);
        assert_eq!(form.handle(&ctrl_s, &sc, 0), Outcome::Continue);
        assert_eq!(form.sel, k);
        // Fixed, Enter moves on.
        type_into(&mut form, "departure", "{ moon = \"Io\" }", &sc);
        form.handle(&key(KeyCode::Enter), &sc, 0);
        assert_eq!(form.sel, k + 1);
    }
}
