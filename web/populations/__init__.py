"""Design populations a company licenses, imported as tables beside the one held."""
