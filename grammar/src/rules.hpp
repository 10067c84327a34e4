// The PEGTL grammar of the task language, version 1: rules only, one short struct each.
// Error messages live in errors.hpp, the AST builders in builders.hpp.
#pragma once

#include <cstddef>
#include <string_view>

#include <tao/pegtl.hpp>

namespace maherp::grammar::rules {

namespace p = tao::pegtl;
using p::at;
using p::eof;
using p::if_must;
using p::must;
using p::not_at;
using p::one;
using p::opt;
using p::plus;
using p::seq;
using p::sor;
using p::star;
using p::until;

// Thrown by the parser's control at a failed `must` or `raise`: the rule that failed and where.
struct syntax_failure {
  const void* rule_id;  // identifies the error table entry
  const char* code;
  const char* message;
  std::size_t offset;
};

// Resynchronises after a syntax error inside R: the state reports it and skips to the next ';'
// (consumed) or to the '}' that closes the enclosing block (not consumed); then the rule succeeds.
// R fails without an exception only through its last alternative, unknown<E>, which leaves the
// failure in the state (st.pending).
template <typename R>
struct guarded {
  using rule_t = guarded;
  using subs_t = p::type_list<R>;

  template <p::apply_mode A, p::rewind_mode M, template <typename...> class Action,
            template <typename...> class Control, typename Input, typename State>
  static bool match(Input& in, State& st) {
    auto saved = in.iterator();
    auto checkpoint = st.checkpoint();
    auto recover = [&](const syntax_failure& f) {
      in.iterator() = saved;
      st.restore(checkpoint);
      st.report(f);
      st.resynchronise(in);
      return true;
    };
    try {
      if (Control<R>::template match<A, p::rewind_mode::required, Action, Control>(in, st)) return true;
    } catch (const syntax_failure& f) {
      return recover(f);
    }
    if (!st.pending) return false;
    const syntax_failure f = *st.pending;
    st.pending.reset();
    return recover(f);
  }
};

// The last alternative of an item rule, where no declaration of the block matched: records E's
// syntax error in the state for the enclosing guarded<> and fails. The same error as p::raise<E>
// without throwing it: every line of a broken file that starts no declaration ends here, and an
// exception unwinds the whole rule stack.
template <typename E>
struct unknown {
  using rule_t = unknown;
  using subs_t = p::empty_list;

  template <p::apply_mode A, p::rewind_mode M, template <typename...> class Action,
            template <typename...> class Control, typename Input, typename State>
  static bool match(Input& in, State& st) {
    st.template fail_with<E>(in);
    return false;
  }
};

// ---- lexical -------------------------------------------------------------------------------
// The rest of a comment, found with one search instead of a rule tried at every character:
// `until<eolf>` (through the next '\n', or to the end) and `until<sor<string<'*', '/'>, eof>>`
// (through the next "*/", or to the end). Both always succeed.
template <bool Block>
struct comment_rest {
  using rule_t = comment_rest;
  using subs_t = p::empty_list;

  template <p::apply_mode A, p::rewind_mode M, template <typename...> class Action,
            template <typename...> class Control, typename Input, typename... States>
  static bool match(Input& in, States&&...) {
    std::string_view rest(in.current(), in.size());
    std::size_t at = Block ? rest.find("*/") : rest.find('\n');
    in.bump(at == std::string_view::npos ? rest.size() : at + (Block ? 2 : 1));
    return true;
  }
};
struct line_comment : seq<p::two<'/'>, comment_rest<false>> {};
struct block_comment : seq<p::string<'/', '*'>, comment_rest<true>> {};
struct comment : sor<line_comment, block_comment> {};
struct ws : star<sor<p::ascii::space, comment>> {};
struct bom : p::string<'\xEF', '\xBB', '\xBF'> {};

template <char C>
struct punct : seq<one<C>, ws> {};
struct semi : punct<';'> {};
struct comma : punct<','> {};
struct colon : punct<':'> {};
struct bar : punct<'|'> {};
struct lbrace : punct<'{'> {};
struct rbrace : punct<'}'> {};
struct lparen : punct<'('> {};
struct rparen : punct<')'> {};
struct lbracket : punct<'['> {};
struct rbracket : punct<']'> {};
struct equals_sign : punct<'='> {};
struct arrow : seq<p::string<'-', '>'>, ws> {};
struct slash : punct<'/'> {};

// Keywords and contextual words: the word, not followed by an identifier character.
#define MAHERP_WORD(name, text) \
  struct name : seq<TAO_PEGTL_KEYWORD(text), ws> {}
MAHERP_WORD(kw_task, "task");
MAHERP_WORD(kw_sampling, "sampling");
MAHERP_WORD(kw_streams, "streams");
MAHERP_WORD(kw_observation, "observation");
MAHERP_WORD(kw_in, "in");
MAHERP_WORD(kw_relation, "relation");
MAHERP_WORD(kw_level, "level");
MAHERP_WORD(kw_label, "label");
MAHERP_WORD(kw_composite, "composite");
MAHERP_WORD(kw_composition, "composition");
MAHERP_WORD(kw_admissible, "admissible");
MAHERP_WORD(kw_transitions, "transitions");
MAHERP_WORD(kw_predictors, "predictors");
MAHERP_WORD(kw_motion, "motion");
MAHERP_WORD(kw_classifier, "classifier");
MAHERP_WORD(kw_for, "for");
MAHERP_WORD(kw_on, "on");
MAHERP_WORD(kw_duration, "duration");
MAHERP_WORD(kw_within, "within");
MAHERP_WORD(kw_confidence, "confidence");
MAHERP_WORD(kw_initial, "initial");
MAHERP_WORD(kw_same, "same");
MAHERP_WORD(kw_other, "other");
MAHERP_WORD(kw_stream, "stream");
MAHERP_WORD(kw_window, "window");
MAHERP_WORD(kw_horizon, "horizon");
MAHERP_WORD(kw_end, "end");
MAHERP_WORD(kw_hz, "Hz");
MAHERP_WORD(kw_s, "s");
MAHERP_WORD(kw_ms, "ms");
MAHERP_WORD(kw_samples, "samples");
MAHERP_WORD(kw_normal, "normal");
MAHERP_WORD(kw_gamma, "gamma");
MAHERP_WORD(kw_lognormal, "lognormal");
MAHERP_WORD(kw_geometric, "geometric");
MAHERP_WORD(kw_uniform, "uniform");
MAHERP_WORD(kw_exactly, "exactly");
MAHERP_WORD(kw_mean, "mean");
MAHERP_WORD(kw_sd, "sd");
#undef MAHERP_WORD

// Any identifier, keywords included: declaring a reserved word is a semantic error with a
// better message than a syntax error could give.
struct name : p::ascii::identifier {};
struct name_t : seq<name, ws> {};
struct name_list : seq<name_t, star<comma, must<name_t>>> {};


struct digits : plus<p::ascii::digit> {};
struct exponent : seq<one<'e', 'E'>, opt<one<'+', '-'>>, digits> {};
struct number : seq<opt<one<'-'>>, digits, opt<one<'.'>, digits>, opt<exponent>> {};
struct number_t : seq<number, ws> {};

struct string_char : sor<seq<one<'\\'>, one<'"', '\\'>>, p::not_one<'"', '\n', '\\'>> {};
struct string_body : until<one<'"'>, string_char> {};
struct string_lit : seq<one<'"'>, must<string_body>> {};

// A word after a number that is no unit (e.g. `sec`) is kept so the checker can name it.
struct bad_unit : seq<p::ascii::identifier, ws> {};
struct unit : sor<kw_hz, kw_ms, kw_samples, kw_s, bad_unit> {};
struct time : seq<number_t, opt<unit>> {};
struct probability : seq<number_t, opt<slash, must<number_t>>> {};

// Names and numbers in a given role, so that each must<> point has its own sentence.
struct task_name : name_t {};
struct level_name : name_t {};
struct level_number : number_t {};
struct composite_name : name_t {};
struct stream_ref : name_t {};
struct unit_word : name_t {};
struct set_name : name_t {};
struct slot_label : name_t {};
struct constraint_right : name_t {};
struct pair_second : name_t {};
struct stream_names : name_list {};
struct channel_names : name_list {};
struct label_names : name_list {};
struct predictor_labels : name_list {};
struct confidence_value : number_t {};
struct window_value : number_t {};
struct horizon_value : number_t {};
struct predictor_path : seq<string_lit, ws> {};

// ---- relations -----------------------------------------------------------------------------
struct relation_atom : name_t {};
struct relations : seq<relation_atom, star<bar, must<relation_atom>>> {};

// ---- durations -----------------------------------------------------------------------------
struct mean_param : seq<kw_mean, must<colon>, must<time>> {};
struct sd_param : seq<kw_sd, must<colon>, must<time>> {};
struct mean_sd : seq<must<lparen>, must<mean_param>, must<comma>, must<sd_param>, must<rparen>> {};
struct normal_dist : seq<kw_normal, mean_sd> {};
struct gamma_dist : seq<kw_gamma, mean_sd> {};
struct lognormal_dist : seq<kw_lognormal, mean_sd> {};
struct geometric_dist : seq<kw_geometric, must<lparen>, must<mean_param>, must<rparen>> {};
struct uniform_dist
    : seq<kw_uniform, must<lparen>, must<time>, must<comma>, must<time>, must<rparen>> {};
struct exactly_dist : seq<kw_exactly, must<lparen>, must<time>, must<rparen>> {};
struct distribution
    : sor<normal_dist, gamma_dist, lognormal_dist, geometric_dist, uniform_dist, exactly_dist> {};
struct within
    : seq<kw_within, must<lbracket>, must<time>, must<comma>, must<time>, must<rbracket>> {};
struct dur : sor<seq<distribution, opt<within>>, within> {};

// ---- task header ---------------------------------------------------------------------------
struct sampling_rate : seq<time> {};
struct sampling : seq<kw_sampling, must<sampling_rate>, must<semi>> {};
struct streams : seq<kw_streams, must<stream_names>, must<semi>> {};
struct unit_clause : seq<kw_in, must<unit_word>> {};
struct observation : seq<kw_observation, must<channel_names>, opt<unit_clause>, must<semi>> {};
struct relation_set : seq<kw_relation, must<set_name>, must<equals_sign>, must<relations>, must<semi>> {};

// ---- levels --------------------------------------------------------------------------------
struct on_clause : seq<kw_on, must<stream_ref>> {};
struct duration_clause : seq<kw_duration, must<dur>> {};
struct label_decl : seq<kw_label, must<label_names>, opt<on_clause>, opt<duration_clause>, must<semi>> {};

struct slot : seq<name_t, colon, must<slot_label>, star<bar, must<slot_label>>, must<semi>> {};
struct composite_duration : seq<kw_duration, must<dur>, must<semi>> {};
struct constraint : seq<name_t, must<relations>, must<constraint_right>, must<semi>> {};
struct unknown_composite_item : p::failure {};
struct composite_item : sor<slot, composite_duration, constraint, unknown<unknown_composite_item>> {};
struct composite_body : star<not_at<one<'}'>>, not_at<eof>, guarded<composite_item>> {};
struct composite : seq<kw_composite, must<composite_name>, must<lbrace>, composite_body, must<rbrace>> {};

struct same_pair : seq<kw_same, must<kw_stream>> {};
struct other_pair : seq<kw_other, must<kw_stream>> {};
struct label_pair : seq<name_t, must<comma>, must<pair_second>> {};
struct pair : sor<same_pair, other_pair, label_pair> {};
struct confidence : seq<kw_confidence, must<confidence_value>> {};
struct rule : seq<pair, must<colon>, must<relations>, opt<confidence>, must<semi>> {};
struct unknown_rule : p::failure {};
struct rule_item : sor<rule, unknown<unknown_rule>> {};
struct rule_body : star<not_at<one<'}'>>, not_at<eof>, guarded<rule_item>> {};
struct composition : seq<kw_composition, must<lbrace>, rule_body, must<rbrace>> {};

struct unknown_level_item : p::failure {};
struct level_item : sor<label_decl, composite, composition, unknown<unknown_level_item>> {};
struct level_body : star<not_at<one<'}'>>, not_at<eof>, guarded<level_item>> {};
struct level : seq<kw_level, must<level_number>, must<level_name>, must<lbrace>, level_body, must<rbrace>> {};

struct admissible : seq<kw_admissible, must<lbrace>, rule_body, must<rbrace>> {};

// ---- transitions ---------------------------------------------------------------------------
struct end_target : kw_end {};
struct target : seq<sor<end_target, name_t>, must<probability>> {};
struct targets : seq<target, star<bar, must<target>>> {};
struct initial_row : seq<kw_initial, must<colon>, must<targets>, must<semi>> {};
struct from_row : seq<name_t, must<arrow>, must<targets>, must<semi>> {};
struct unknown_row : p::failure {};
struct row_item : sor<initial_row, from_row, unknown<unknown_row>> {};
struct row_body : star<not_at<one<'}'>>, not_at<eof>, guarded<row_item>> {};
struct transitions : seq<kw_transitions, opt<on_clause>, must<lbrace>, row_body, must<rbrace>> {};

// ---- predictors ----------------------------------------------------------------------------
struct predictor_kind : sor<kw_motion, kw_classifier> {};
struct window_clause : seq<kw_window, must<window_value>> {};
struct horizon_clause : seq<kw_horizon, must<horizon_value>> {};
struct predictor : seq<predictor_kind, must<predictor_path>, must<kw_for>, must<predictor_labels>, opt<window_clause>,
                       opt<horizon_clause>, must<semi>> {};
struct unknown_predictor : p::failure {};
struct predictor_item : sor<predictor, unknown<unknown_predictor>> {};
struct predictor_body : star<not_at<one<'}'>>, not_at<eof>, guarded<predictor_item>> {};
struct predictors : seq<kw_predictors, must<lbrace>, predictor_body, must<rbrace>> {};

// ---- the task ------------------------------------------------------------------------------
struct unknown_item : p::failure {};
struct item : sor<sampling, streams, observation, relation_set, level, admissible, transitions, predictors,
                  unknown<unknown_item>> {};
struct task_body : star<not_at<one<'}'>>, not_at<eof>, guarded<item>> {};
struct task : seq<kw_task, must<task_name>, must<lbrace>, task_body, must<rbrace>> {};
struct file : seq<opt<bom>, ws, must<task>> {};

}  // namespace maherp::grammar::rules
