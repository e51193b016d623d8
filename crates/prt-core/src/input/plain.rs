//! The plainest whole input, read by hand: a top-level object whose routes
//! are each only an `id` (a string with no escape) and `waypoints`, as a
//! GIS or CAD export writes them. Everything else in the object is left as
//! text for serde to read.
//!
//! serde gives no access to a number's text, and a dense route is mostly
//! numbers, which its parse reads at some 400 instructions each; taking the
//! waypoints' text through serde as a raw value costs some 180 a number in
//! its scan alone. So the routes array is read here, the waypoints by
//! [`Reader::points`], and the other keys' values are cut out as they stand
//! and given to serde as an object of their own.
//!
//! This reader refuses with `None` anything of another form (a route with
//! another key, a key given twice, an escape in an id or a key, no routes),
//! and the caller then reads the whole text through serde, as before.

use super::points::Reader;

/// A route as its id and its waypoints.
pub(super) type PlainRoute<'a> = (&'a str, Vec<[f64; 3]>);

/// The input's routes, and its other keys with their values as the text of
/// one JSON object, for serde to read.
pub(super) struct PlainInput<'a> {
    pub routes: Vec<PlainRoute<'a>>,
    pub others: String,
}

/// `text` in the plain form, or `None`.
pub(super) fn input(text: &str) -> Option<PlainInput<'_>> {
    let mut r = Reader::new(text)?;
    r.ws();
    r.eat(b'{')?;
    let mut routes = None;
    let mut others = String::from("{");
    loop {
        r.ws();
        let key = r.plain_string()?;
        r.ws();
        r.eat(b':')?;
        r.ws();
        if key == "routes" {
            if routes.is_some() {
                return None;
            }
            routes = Some(routes_of(&mut r)?);
        } else {
            let value = r.skip_value()?;
            if others.len() > 1 {
                others.push(',');
            }
            for part in ["\"", key, "\":", value] {
                others.push_str(part);
            }
        }
        r.ws();
        match r.next()? {
            b',' => {}
            b'}' => break,
            _ => return None,
        }
    }
    r.ws();
    if !r.at_end() {
        return None;
    }
    others.push('}');
    Some(PlainInput {
        routes: routes?,
        others,
    })
}

/// The routes array from here, each route only an id and waypoints.
fn routes_of<'a>(r: &mut Reader<'a>) -> Option<Vec<PlainRoute<'a>>> {
    r.eat(b'[')?;
    let mut routes = Vec::new();
    r.ws();
    if r.peek() == Some(b']') {
        r.next();
        return Some(routes);
    }
    loop {
        r.eat(b'{')?;
        let (mut id, mut points) = (None, None);
        loop {
            r.ws();
            let key = r.plain_string()?;
            r.ws();
            r.eat(b':')?;
            r.ws();
            match key {
                "id" if id.is_none() => id = Some(r.plain_string()?),
                "waypoints" if points.is_none() => {
                    let expected = routes.last().map_or(0, |(_, p): &PlainRoute| p.len());
                    points = Some(r.points(expected)?.0)
                }
                _ => return None,
            }
            r.ws();
            match r.next()? {
                b',' => {}
                b'}' => break,
                _ => return None,
            }
        }
        routes.push((id?, points?));
        r.ws();
        match r.next()? {
            b',' => r.ws(),
            b']' => return Some(routes),
            _ => return None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_routes_and_the_other_keys_text() {
        let text = r#" {"description": "a \"b\" [c]", "step_m": 0.5,
            "routes": [{"id": "r1", "waypoints": [[0, 0], [1, 2]]},
                       {"waypoints": [[0, 0, 1], [3, 4, 5]], "id": "é"}],
            "vehicle": {"mass_kg": [1, {"x": "}"}]}, "limits": null} "#;
        let plain = input(text).unwrap();
        assert_eq!(
            plain.routes,
            vec![
                ("r1", vec![[0.0, 0.0, 0.0], [1.0, 2.0, 0.0]]),
                ("é", vec![[0.0, 0.0, 1.0], [3.0, 4.0, 5.0]]),
            ]
        );
        assert_eq!(
            plain.others,
            r#"{"description":"a \"b\" [c]","step_m":0.5,"vehicle":{"mass_kg": [1, {"x": "}"}]},"limits":null}"#
        );
        assert_eq!(input(r#"{"routes": []}"#).map(|i| i.routes.len()), Some(0));
    }

    /// Other forms go to serde.
    #[test]
    fn other_forms_are_refused() {
        for text in [
            r#"{"step_m": 0.5}"#,
            r#"{}"#,
            r#"[]"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]]}], "routes": []}"#,
            r#"{"routes": [{"id": "a", "id": "b", "waypoints": [[0, 0]]}]}"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]], "waypoints": [[0, 0]]}]}"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]], "max_speed_mps": 5}]}"#,
            r#"{"routes": [{"id": "a\u0041", "waypoints": [[0, 0]]}]}"#,
            r#"{"routes": [{"id": 5, "waypoints": [[0, 0]]}]}"#,
            r#"{"routes": [{"waypoints": [[0, 0]]}]}"#,
            r#"{"routes": [{"id": "a"}]}"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]]},]}"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]]}] x}"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]]}]} x"#,
            r#"{"routes": [{"id": "a", "waypoints": [[0, 0]]}], "step_m": }"#,
            r#"{"routes": null}"#,
            r#"{"st\u0065p_m": 1, "routes": []}"#,
            "{\"routes\": [{\"id\": \"a\tb\", \"waypoints\": []}]}",
        ] {
            assert!(input(text).is_none(), "{text}");
        }
    }
}
