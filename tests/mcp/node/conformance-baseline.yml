# The conformance suite's server scenarios that ilmr-mcp does not pass, and
# why (docs/MCP.md, "Conformance"). The suite fails on any failure not
# listed here and on a listed scenario that passes, so this list stays true.
server:
  # No `logging` capability: ilmr-mcp logs to stderr, sends no log messages.
  - logging-set-level
  # No `completions` capability (no prompt argument or resource template completes).
  - completion-complete
  # These call the suite's own test tools (test_simple_text, test_image_content,
  # test_audio_content, test_embedded_resource, test_multiple_content_types,
  # test_error_handling, …); ilmr-mcp has only its ILMR tools, whose results
  # the SDK client test checks.
  - tools-call-simple-text
  - tools-call-image
  - tools-call-audio
  - tools-call-embedded-resource
  - tools-call-mixed-content
  - tools-call-error
  # …and these need server-to-client messages during a call (log and
  # progress notifications, sampling and elicitation requests) on an SSE
  # stream, which ilmr-mcp does not open.
  - tools-call-with-logging
  - tools-call-with-progress
  - tools-call-sampling
  - tools-call-elicitation
  - elicitation-sep1034-defaults
  - elicitation-sep1330-enums
  # The suite's test resources (test://static-text, test://static-binary,
  # test://template/{id}/data) and resource subscriptions (not offered).
  - resources-read-text
  - resources-read-binary
  - resources-templates-read
  - resources-subscribe
  - resources-unsubscribe
  # The suite's test prompts (test_simple_prompt, test_prompt_with_arguments, …).
  - prompts-get-simple
  - prompts-get-with-args
  - prompts-get-embedded-resource
  - prompts-get-with-image
