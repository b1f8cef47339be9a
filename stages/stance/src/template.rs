//! Placeholder templates: `{name}` and `{kind.name}`, `{{`/`}}` for braces.
//!
//! A template is parsed once into literal and placeholder pieces; rendering
//! asks a resolver for each placeholder and fails with the unknown name, so
//! the caller can say which stage and key held it.

use anyhow::{Result, bail};

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Piece {
    Literal(String),
    Placeholder(String),
}

/// Split a template into pieces. Errors on an unclosed `{`, a stray `}` or
/// an empty or malformed name.
pub fn parse(template: &str) -> Result<Vec<Piece>> {
    let mut pieces = Vec::new();
    let mut literal = String::new();
    let mut chars = template.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '{' if chars.peek() == Some(&'{') => {
                chars.next();
                literal.push('{');
            }
            '}' if chars.peek() == Some(&'}') => {
                chars.next();
                literal.push('}');
            }
            '{' => {
                let mut name = String::new();
                loop {
                    match chars.next() {
                        Some('}') => break,
                        Some(c) if c.is_ascii_alphanumeric() || c == '_' || c == '.' => name.push(c),
                        Some(c) => bail!("`{template}`: character `{c}` in a placeholder name"),
                        None => bail!("`{template}`: `{{` is not closed (write `{{{{` for a brace)"),
                    }
                }
                if name.is_empty() || name.starts_with('.') || name.ends_with('.') {
                    bail!("`{template}`: empty or malformed placeholder `{{{name}}}`");
                }
                if !literal.is_empty() {
                    pieces.push(Piece::Literal(std::mem::take(&mut literal)));
                }
                pieces.push(Piece::Placeholder(name));
            }
            '}' => bail!("`{template}`: stray `}}` (write `}}}}` for a brace)"),
            c => literal.push(c),
        }
    }
    if !literal.is_empty() {
        pieces.push(Piece::Literal(literal));
    }
    Ok(pieces)
}

/// The names of the placeholders in a template.
pub fn placeholders(template: &str) -> Result<Vec<String>> {
    Ok(parse(template)?
        .into_iter()
        .filter_map(|p| match p {
            Piece::Placeholder(n) => Some(n),
            Piece::Literal(_) => None,
        })
        .collect())
}

/// Render a template where every placeholder has one value.
pub fn render(template: &str, mut resolve: impl FnMut(&str) -> Result<String>) -> Result<String> {
    let mut out = String::new();
    for piece in parse(template)? {
        match piece {
            Piece::Literal(s) => out.push_str(&s),
            Piece::Placeholder(name) => out.push_str(&resolve(&name)?),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_renders() {
        assert_eq!(
            parse("a{b}c{in.x}").unwrap(),
            vec![Piece::Literal("a".into()), Piece::Placeholder("b".into()), Piece::Literal("c".into()), Piece::Placeholder("in.x".into())]
        );
        let r = render("{{x}} {y}", |n| Ok(format!("<{n}>"))).unwrap();
        assert_eq!(r, "{x} <y>");
        assert!(parse("{open").is_err());
        assert!(parse("close}").is_err());
        assert!(parse("{}").is_err());
        assert!(parse("{a b}").is_err());
    }
}
