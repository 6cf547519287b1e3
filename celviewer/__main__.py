from celviewer.cli import main

raise SystemExit(main())
