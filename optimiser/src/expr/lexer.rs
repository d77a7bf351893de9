//! Tokens of the expression language, each with the character column where it starts.

use super::ExprError;

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    Num(f64),
    /// A name: `a1`, `exc.a`, `body.a[1]`, or any text in double quotes.
    Name {
        text: String,
        quoted: bool,
    },
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
    Equals,
    /// `@`, naming a load case: `rms(a1)@heavy`.
    At,
    /// `<=` and `>=`, for constraints.
    Le,
    Ge,
    End,
}

impl Tok {
    /// How an error names what it found.
    pub fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("the number {v}"),
            Tok::Name { text, .. } => format!("'{text}'"),
            Tok::Plus => "'+'".into(),
            Tok::Minus => "'-'".into(),
            Tok::Star => "'*'".into(),
            Tok::Slash => "'/'".into(),
            Tok::Caret => "'^'".into(),
            Tok::LParen => "'('".into(),
            Tok::RParen => "')'".into(),
            Tok::Comma => "','".into(),
            Tok::Equals => "'='".into(),
            Tok::At => "'@'".into(),
            Tok::Le => "'<='".into(),
            Tok::Ge => "'>='".into(),
            Tok::End => "the end of the expression".into(),
        }
    }
}

/// A token and the (0-based) character column of its first character.
#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub col: usize,
}

fn name_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_'
}

fn name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The tokens of `src`, ending with [`Tok::End`].
pub fn lex(src: &str) -> Result<Vec<Token>, ExprError> {
    let chars: Vec<char> = src.chars().collect();
    let err = |col: usize, msg: String| ExprError::new(src, col, msg);
    let mut out = vec![];
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let start = i;
        let single = match c {
            '+' => Some(Tok::Plus),
            '-' => Some(Tok::Minus),
            '*' => Some(Tok::Star),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' => Some(Tok::LParen),
            ')' => Some(Tok::RParen),
            ',' => Some(Tok::Comma),
            '@' => Some(Tok::At),
            _ => None,
        };
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if let Some(tok) = single {
            out.push(Token { tok, col: start });
            i += 1;
            continue;
        }
        if c == '<' || c == '>' || c == '=' {
            let next = chars.get(i + 1).copied();
            let tok = match (c, next) {
                ('<', Some('=')) => Tok::Le,
                ('>', Some('=')) => Tok::Ge,
                ('=', Some('=')) => {
                    return Err(err(
                        start,
                        "'==' is not an operator: use '=' only in from=T, to=T".into(),
                    ))
                }
                ('=', _) => Tok::Equals,
                _ => {
                    return Err(err(
                        start,
                        format!("'{c}' is not an operator: expected '<=' or '>='"),
                    ))
                }
            };
            i += if tok == Tok::Equals { 1 } else { 2 };
            out.push(Token { tok, col: start });
            continue;
        }
        if c.is_ascii_digit() || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
            if i < chars.len() && chars[i] == '.' {
                i += 1;
                while i < chars.len() && chars[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let e = i;
                i += 1;
                if i < chars.len() && (chars[i] == '+' || chars[i] == '-') {
                    i += 1;
                }
                if !(i < chars.len() && chars[i].is_ascii_digit()) {
                    return Err(err(
                        e,
                        "expected the exponent's digits after 'e' (as in 1e-3)".into(),
                    ));
                }
                while i < chars.len() && chars[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < chars.len() && name_start(chars[i]) {
                return Err(err(
                    i,
                    format!(
                        "expected an operator after the number {}, found '{}'",
                        chars[start..i].iter().collect::<String>(),
                        chars[i]
                    ),
                ));
            }
            let text: String = chars[start..i].iter().collect();
            let v: f64 = text
                .parse()
                .map_err(|_| err(start, format!("'{text}' is not a number")))?;
            if !v.is_finite() {
                return Err(err(start, format!("the number {text} is too large")));
            }
            out.push(Token {
                tok: Tok::Num(v),
                col: start,
            });
            continue;
        }
        if name_start(c) {
            // Structured names: parts joined by '.', each with optional [index].
            loop {
                while i < chars.len() && name_char(chars[i]) {
                    i += 1;
                }
                while i < chars.len() && chars[i] == '[' {
                    let open = i;
                    i += 1;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                    if !(i < chars.len() && chars[i] == ']') || i == open + 1 {
                        return Err(err(
                            open,
                            "expected an index such as [1] in the name".into(),
                        ));
                    }
                    i += 1;
                }
                if i + 1 < chars.len() && chars[i] == '.' && name_start(chars[i + 1]) {
                    i += 1;
                } else {
                    break;
                }
            }
            out.push(Token {
                tok: Tok::Name {
                    text: chars[start..i].iter().collect(),
                    quoted: false,
                },
                col: start,
            });
            continue;
        }
        if c == '"' {
            i += 1;
            let from = i;
            while i < chars.len() && chars[i] != '"' {
                i += 1;
            }
            if i == chars.len() {
                return Err(err(start, "expected the closing '\"' of this name".into()));
            }
            let text: String = chars[from..i].iter().collect();
            if text.is_empty() {
                return Err(err(start, "expected a name between the quotes".into()));
            }
            i += 1;
            out.push(Token {
                tok: Tok::Name { text, quoted: true },
                col: start,
            });
            continue;
        }
        return Err(err(
            start,
            format!("unexpected character '{c}': expected a number, a name, an operator (+ - * / ^) or parentheses"),
        ));
    }
    out.push(Token {
        tok: Tok::End,
        col: chars.len(),
    });
    Ok(out)
}
