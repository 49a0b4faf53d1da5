//! Unit tests of `logs.rs`.

use super::*;

fn read(text: &str, column: &str) -> CoreResult<Vec<i64>> {
    read_integer_column(text.as_bytes(), column)
}

fn message(text: &[u8], column: &str) -> String {
    read_integer_column(text, column).unwrap_err().to_string()
}

#[test]
fn reads_the_chosen_column() {
    assert_eq!(read("t,c\n0.0,5\n0.1,-7\n", "c"), Ok(vec![5, -7]));
    assert_eq!(read("t,c\n0.0,5\n0.1,-7\n", "c").unwrap().len(), 2);
    assert_eq!(read("c\n1", "c"), Ok(vec![1])); // no final newline
    assert_eq!(read("c\n+3\n-0\n007\n", "c"), Ok(vec![3, 0, 7]));
    // the other columns are not parsed
    assert_eq!(read("a,c,b\nx, 1 ,\ny,2,z\n", "c"), Ok(vec![1, 2]));
}

#[test]
fn spaces_crlf_and_bom_are_fine() {
    let text = "\u{feff} time ,\tcount \r\n0.0 ,  12\t\r\n0.1, -3\r\n";
    assert_eq!(read(text, "count"), Ok(vec![12, -3]));
    assert_eq!(read("\u{feff}c\r\n1\r\n2", "c"), Ok(vec![1, 2]));
    // the micromouse logs: spaces after the commas, no final newline
    let mouse = "time,  leftEncoder,  rightEncoder\n7170,  0,  0\n7175,  -1,  2";
    assert_eq!(read(mouse, "leftEncoder"), Ok(vec![0, -1]));
    assert_eq!(read(mouse, "rightEncoder"), Ok(vec![0, 2]));
}

#[test]
fn slow_path_reads_what_the_fast_path_leaves() {
    // more than 19 digits, but an i64 all the same
    assert_eq!(read("c\n00000000000000000000042\n", "c"), Ok(vec![42]));
    assert_eq!(read("c\n-000000000000000000009\n", "c"), Ok(vec![-9]));
    // a CR at the very end of the text ends the last line
    assert_eq!(read("c\n1\r\n2\r", "c"), Ok(vec![1, 2]));
    // a CR inside another column, or before a comma, is refused
    assert!(message(b"a,c\nx\ry,1\n", "c").starts_with("line 2: a carriage return"));
    assert!(message(b"a,c\n0\r,1\n", "c").starts_with("line 2: a carriage return"));
    // every position of the chosen column
    let text = "a,b,c\n1,2,3\n4,5,6";
    assert_eq!(read(text, "a"), Ok(vec![1, 4]));
    assert_eq!(read(text, "b"), Ok(vec![2, 5]));
    assert_eq!(read(text, "c"), Ok(vec![3, 6]));
    for (good, value) in [
        ("1", 1),
        ("+1", 1),
        (" \t-12\t ", -12),
        ("9223372036854775807", i64::MAX),
    ] {
        assert_eq!(parse_plain(good.as_bytes()), Some(value), "{good}");
    }
    for other in [
        "",
        "+",
        "-",
        "1 2",
        "1.0",
        "9223372036854775808",
        "00000000000000000001",
    ] {
        assert_eq!(parse_plain(other.as_bytes()), None, "{other}");
    }
    assert_eq!(parse_plain(b"-9223372036854775808"), Some(i64::MIN));
}

#[test]
fn int64_limits() {
    let text = format!("c\n{}\n{}\n", i64::MAX, i64::MIN);
    assert_eq!(read(&text, "c"), Ok(vec![i64::MAX, i64::MIN]));
    assert_eq!(
        message(b"c\n1\n9223372036854775808\n", "c"),
        "line 3, column 'c': expected an integer in the int64 range \
         [-9223372036854775808, 9223372036854775807], got '9223372036854775808'"
    );
    assert!(message(b"c\n-9223372036854775809\n", "c").contains("int64 range"));
}

#[test]
fn non_integers_name_line_column_and_text() {
    let log = b"t,count\n0,1\n1,2\n2,2.5\n";
    assert_eq!(
        message(log, "count"),
        "line 4, column 'count': expected an integer, got '2.5'"
    );
    for (bad, shown) in [
        ("1 # x", "'1 # x'"),
        ("1e3", "'1e3'"),
        ("0x10", "'0x10'"),
        ("1_000", "'1_000'"),
        ("nan", "'nan'"),
        ("--1", "'--1'"),
        ("+", "'+'"),
        ("\"3\"", "'\"3\"'"),
        ("1\u{a0}", "'1\\xa0'"),
        ("٣", "'٣'"),
    ] {
        let text = format!("c\n0\n{bad}\n");
        assert_eq!(
            message(text.as_bytes(), "c"),
            format!("line 3, column 'c': expected an integer, got {shown}"),
            "{bad}"
        );
    }
    assert_eq!(
        message(b"a,c\n1, \n", "c"),
        "line 2, column 'c': expected an integer, got an empty value"
    );
}

#[test]
fn blank_comment_missing_and_extra_lines_are_refused() {
    assert_eq!(
        message(b"c\n0\n\n2\n3\n", "c"),
        "line 3: blank line; expected a value"
    );
    assert_eq!(
        message(b"a,c\n0,1\n  \t\n", "c"),
        "line 3: blank line; expected 2 comma-separated values, as in the header"
    );
    assert!(message(b"c\n0\n1\n\n", "c").starts_with("line 4: blank line"));
    assert_eq!(
        message(b"c\n# comment\n1\n", "c"),
        "line 2, column 'c': expected an integer, got '# comment'"
    );
    assert_eq!(
        message(b"a,b,c\n1,2,3\n1,2\n", "a"),
        "line 3, column 'c': missing value; the line has 2 of the header's 3 values"
    );
    assert_eq!(
        message(b"a,b,c\n1,2,3\n1,2,3,4\n", "a"),
        "line 3: extra value '4' in column 4; the header names 3 columns"
    );
    assert_eq!(
        message(b"c\n1,\n", "c"),
        "line 2: extra value '' in column 2; the header names 1 column"
    );
}

#[test]
fn header_is_checked() {
    assert_eq!(
        message(b"a,c,a\n1,2,3\n", "c"),
        "line 1: column name 'a' appears twice (columns 1 and 3); names must be distinct"
    );
    assert!(message(b"c , c\n1,2\n", "c").contains("appears twice (columns 1 and 2)"));
    assert_eq!(
        message(b"a,,c\n1,2,3\n", "c"),
        "line 1: column 2 of the header has no name; every column needs a distinct name"
    );
    assert_eq!(
        message(b"time,count\n0,1\n", "cnt"),
        "line 1: column must be one of the header's names ['time', 'count'], got 'cnt'"
    );
    assert!(message(b"count\n1\n", "count ").contains("got 'count '"));
    let many: Vec<String> = (0..30).map(|i| format!("n{i}")).collect();
    let text = format!("{}\n", many.join(","));
    assert!(message(text.as_bytes(), "x").contains("'n19', ... (30 names)]"));
}

#[test]
fn empty_and_header_only_logs_are_errors() {
    for empty in [&b""[..], b"\n", b"\xef\xbb\xbf", b"  \r\n"] {
        assert_eq!(
            message(empty, "c"),
            "line 1: expected a header row of column names, got an empty line",
            "{empty:?}"
        );
    }
    for header_only in [&b"c"[..], b"c\n", b"t,c\r\n"] {
        assert_eq!(
            message(header_only, "c"),
            "line 2: no samples; the log has a header row only"
        );
    }
}

#[test]
fn encoding_errors_give_the_line() {
    assert_eq!(
        message(b"c\n1\n2\xe9\n", "c"),
        "line 3: not UTF-8 text: byte 0xe9 at byte 2 of the line; the log must be UTF-8 \
         (or ASCII) text"
    );
    assert!(message(b"\xff\xfec\x00\n\x00", "c").contains("UTF-16"));
    assert!(message(b"\xfe\xff\x00c", "c").contains("UTF-16"));
    // a latin-1 header
    assert!(message(b"z\xe4hler\n1\n", "c").starts_with("line 1: not UTF-8"));
}

#[test]
fn stray_carriage_returns_and_control_characters() {
    assert_eq!(
        message(b"c\r1\r2\r", "c"),
        "line 1: a carriage return inside the line; lines must end in LF or CRLF"
    );
    assert_eq!(
        message(b"c\n1\x00\n", "c"),
        "line 2, column 'c': expected an integer, got '1\\x00'"
    );
    // a second byte-order mark (two files joined) is shown, not hidden
    assert_eq!(
        message("c\n1\n\u{feff}2\n".as_bytes(), "c"),
        "line 3, column 'c': expected an integer, got '\\ufeff2'"
    );
}

#[test]
fn long_values_are_cut_in_messages() {
    let text = format!("c\n{}x\n", "9".repeat(1000));
    let msg = message(text.as_bytes(), "c");
    assert!(msg.contains("expected an integer, got '99"), "{msg}");
    assert!(msg.ends_with("...'"), "{msg}");
    assert!(msg.len() < 120, "{msg}");
}

#[test]
fn errors_are_invalid_input() {
    let e = read("c\nx\n", "c").unwrap_err();
    assert!(e.is_invalid_input() && !e.is_wrong_type());
    assert!(matches!(e, CoreError::Format { line: 2, .. }));
}

#[test]
fn header_names_are_listed_up_to_twenty() {
    let names: Vec<String> = (0..21).map(|i| format!("n{i}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let twenty = name_list(&names[..20]);
    assert!(
        twenty.ends_with("'n19']") && !twenty.contains("..."),
        "{twenty}"
    );
    let cut = name_list(&names);
    assert!(
        cut.ends_with("'n19', ... (21 names)]") && !cut.contains("n20"),
        "{cut}"
    );
    assert_eq!(name_list(&[]), "[]");
}

#[test]
fn empty_first_fields_and_a_comma_first_in_the_data() {
    // The data's first byte a comma (an empty first field), and empty fields
    // elsewhere in the columns that are not read.
    assert_eq!(read("a,c\n,5\n,-6", "c"), Ok(vec![5, -6]));
    assert_eq!(read("a,c,b\n,7,\n,8,x\n", "c"), Ok(vec![7, 8]));
}
