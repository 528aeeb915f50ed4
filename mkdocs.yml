# The documentation site: the guides in docs/ and an API reference generated from the docstrings
# (mkdocstrings); every page of docs/ is in the site's navigation.  `mkdocs build --strict`
# (warnings are errors) is run by the test suite.
site_name: wmr-sense
site_description: Simulated sensors, pose estimators and the book's controllers for wheeled mobile robots
docs_dir: docs
site_dir: site
strict: true
theme:
  name: mkdocs
exclude_docs: |
  *.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            docstring_style: sphinx
            members_order: source
            filters: ["!^_"]
