//! Whether diagnostics are drawn in colour: what the user asked for, resolved against the
//! stream they go to and the `NO_COLOR` convention (<https://no-color.org>).

use std::ffi::OsStr;

/// What the user asked for, as `--color auto|always|never` spells it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColorChoice {
    /// Colour on a terminal, unless `NO_COLOR` is set.
    #[default]
    Auto,
    /// Colour even into a pipe or a file, and whatever `NO_COLOR` says.
    Always,
    Never,
}

/// How [`super::render_text_with`] draws: plain text, or with ANSI colour codes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Colors {
    /// What tests, files and pipes get.
    #[default]
    Plain,
    Ansi,
}

impl ColorChoice {
    pub const ALL: [ColorChoice; 3] = [ColorChoice::Auto, ColorChoice::Always, ColorChoice::Never];

    pub fn as_str(self) -> &'static str {
        match self {
            ColorChoice::Auto => "auto",
            ColorChoice::Always => "always",
            ColorChoice::Never => "never",
        }
    }

    /// The colours for a stream that is a terminal or not, reading `NO_COLOR` from the
    /// environment.
    pub fn resolve(self, is_terminal: bool) -> Colors {
        self.resolve_with(is_terminal, std::env::var_os("NO_COLOR").as_deref())
    }

    /// [`Self::resolve`] with the value of `NO_COLOR` given. As cargo and clap do, any
    /// non-empty value turns colour off under `auto`, and `always` wins over it: whoever wrote
    /// `--color always` asked for colour in this very run.
    pub fn resolve_with(self, is_terminal: bool, no_color: Option<&OsStr>) -> Colors {
        let no_color = no_color.is_some_and(|v| !v.is_empty());
        match self {
            ColorChoice::Always => Colors::Ansi,
            ColorChoice::Auto if is_terminal && !no_color => Colors::Ansi,
            ColorChoice::Auto | ColorChoice::Never => Colors::Plain,
        }
    }
}

impl std::fmt::Display for ColorChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A `--color` value that is not one of [`ColorChoice::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a colour choice; use `auto`, `always` or `never`")]
pub struct UnknownColorChoice(pub String);

impl std::str::FromStr for ColorChoice {
    type Err = UnknownColorChoice;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ColorChoice::ALL.into_iter().find(|c| c.as_str() == s).ok_or_else(|| UnknownColorChoice(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_colours_terminals_only_and_yields_to_no_color() {
        let set = Some(OsStr::new("1"));
        let empty = Some(OsStr::new(""));
        assert_eq!(ColorChoice::Auto.resolve_with(true, None), Colors::Ansi);
        assert_eq!(ColorChoice::Auto.resolve_with(false, None), Colors::Plain);
        assert_eq!(ColorChoice::Auto.resolve_with(true, set), Colors::Plain);
        // An empty NO_COLOR is as good as unset (no-color.org).
        assert_eq!(ColorChoice::Auto.resolve_with(true, empty), Colors::Ansi);
    }

    #[test]
    fn always_and_never_ignore_the_stream_and_no_color() {
        for (terminal, no_color) in [(true, None), (false, None), (true, Some(OsStr::new("1")))] {
            assert_eq!(ColorChoice::Always.resolve_with(terminal, no_color), Colors::Ansi);
            assert_eq!(ColorChoice::Never.resolve_with(terminal, no_color), Colors::Plain);
        }
    }

    #[test]
    fn parses_the_three_names_and_names_them_when_wrong() {
        for choice in ColorChoice::ALL {
            assert_eq!(choice.as_str().parse(), Ok(choice));
        }
        let wrong = "yes".parse::<ColorChoice>().unwrap_err();
        assert_eq!(wrong.to_string(), "`yes` is not a colour choice; use `auto`, `always` or `never`");
    }
}
