# Jotter: notes and todo lists.
name: notes
title: Jotter
device_class: phone
icon: note
state: {draft: "", notes: 0, todos: 0, done: 0, pinned: false, sort_new: true, reminders: false}
start: notes
templates:
  tabs: &tabs
    id: tabs
    kind: tabbar
    tabs:
      - {text: Notes, icon: note, action: {handler: nav.notes, lines: 2, goto: notes, replace: true}}
      - {text: Todo, icon: check, action: {handler: nav.todo, lines: 2, goto: todo, replace: true}}
      - {text: Settings, icon: settings, action: {handler: nav.settings, lines: 2, goto: settings, replace: true}}
screens:
  - id: notes
    title: Notes
    enter_lines: 7
    widgets:
      - {id: sync, kind: icon, icon: bell, box: [316, 54, 404, 100], action: {lines: 3, goto: sync}}
      - {id: count, kind: text, text: "{notes} notes"}
      - {id: new_note, kind: button, text: New note, icon: plus, action: {lines: 3, set: {draft: "\"\""}, goto: edit}}
      - id: note_list
        kind: list
        rows: [Shopping list, Meeting notes, Ideas, Recipes, Books to read, Travel plan, Passwords hint, Birthday gifts,
               Workout log, Quotes]
        row_action: {handler: notes.open, lines: 3, guard: "notes > 0", goto: view_note, then_lines: 2, else: {lines: 2, goto: view_note}}
      - *tabs
  - id: edit
    title: Edit note
    back_button: true
    enter_lines: 5
    widgets:
      - {id: body_label, kind: text, text: Note text}
      - {id: body, kind: input, text: Write something, bind: draft, sample: "buy milk"}
      - {id: pin, kind: checkbox, text: Pin to top, bind: pinned}
      - id: save
        kind: button
        text: Save
        action: {lines: 5, guard: "draft != \"\"", set: {notes: "notes + 1"}, back: true, then_lines: 3, else: {lines: 2}}
  - id: view_note
    title: Note
    back_button: true
    enter_lines: 4
    widgets:
      - {id: note_img, kind: image, icon: note, height: 200}
      - {id: note_text, kind: text, text: "Last edited today"}
      - {id: delete, kind: button, text: Delete, action: {lines: 2, goto: confirm_delete}}
  - id: confirm_delete
    title: Delete note?
    modal: true
    enter_lines: 2
    widgets:
      - {id: del_text, kind: text, text: "This cannot be undone"}
      - id: del_yes
        kind: button
        text: Delete
        action: {lines: 4, guard: "notes > 0", set: {notes: "notes - 1"}, back: true, then_lines: 2, else: {lines: 2, back: true}}
      - {id: del_no, kind: button, text: Cancel, action: {lines: 1, back: true}}
  - id: todo
    title: Todo
    enter_lines: 6
    widgets:
      - {id: progress, kind: text, text: "{done} of {todos} done"}
      - {id: add_todo, kind: button, text: Add task, icon: plus, action: {lines: 3, guard: "todos < 20", set: {todos: "todos + 1"}, then_lines: 1, else: {lines: 2}}}
      - id: tasks
        kind: list
        rows: [Call mum, Pay rent, Water plants, Fix bike, Book dentist, Clean kitchen, Reply emails, Backup laptop]
        row_action: {handler: todo.toggle, lines: 4, guard: "done < todos", set: {done: "done + 1"}, then_lines: 2, else: {lines: 2}}
      - *tabs
  - id: settings
    title: Settings
    enter_lines: 5
    widgets:
      - {id: sort, kind: switch, text: Newest first, bind: sort_new, action: {lines: 2, guard: "sort_new", then_lines: 1, else: {lines: 2}}}
      - {id: remind, kind: switch, text: Reminders, bind: reminders, action: {lines: 2}}
      - id: apply
        kind: button
        text: Apply
        action: {lines: 4, guard: "reminders", goto: reminder_setup, then_lines: 2, else: {lines: 2}}
      - *tabs
  - id: reminder_setup
    title: Reminders
    back_button: true
    enter_lines: 5
    widgets:
      - {id: r_info, kind: text, text: "Daily reminder at 9:00"}
      - {id: r_img, kind: image, icon: bell, height: 200}
      - {id: r_ok, kind: button, text: Done, action: {lines: 2, back: true}}
  - id: sync
    title: Sync
    back_button: true
    enter_lines: 4
    widgets:
      - {id: s_info, kind: text, text: "Last sync: never"}
      - {id: s_now, kind: button, text: Sync now, action: {lines: 5, guard: "notes > 0", then_lines: 3, else: {lines: 2}}}
crashes:
  - {id: crash_pinned_save, screen: edit, widget: save, when: "pinned and draft != \"\" and notes >= 1"}
  - {id: crash_todo_sort, screen: todo, widget: tasks, when: "not sort_new and todos > 0"}
freezes:
  - {id: anr_sync, screen: sync, widget: s_now, when: "notes > 0", seconds: 5.0, dialog: true}
